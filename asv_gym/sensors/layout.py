"""Layouts (``asv_gym.physics.layout.Layout``) of the sensors' and the navigation filter's packed
buffers; every constant below is generated from these declarations.

``SensorSuite`` (``suite.py``), per vehicle:

* ``VEHICLE`` (N_V) ``SensorSuite.vs``, constants ``V_*``: T0 the time of the first ``measure``
  after reset (s); NGPS, NCMP, NGYR the number of GPS fixes, compass and gyro samples taken
  since then; TGPS, TBIAS the time of the last fix and of the last gyro-bias step (s); GM (2)
  the Gauss-Markov GPS error [north, east] (m); BIAS (3) the gyro bias [p, q, r] (rad/s).
* ``MEASUREMENT`` (N_M) ``SensorSuite.out``, constants ``M_*``: GPS (2) position [north, east]
  (m); SOG (m/s), COG (rad) speed and course over ground; COMPASS heading (rad); GYRO (3)
  body rates (rad/s).
* ``FLAGS`` (N_F) ``SensorSuite.flags`` (bool), constants ``F_*``: VALID (a fix has arrived
  since reset), FIX, CMP, GYRO (a new fix / compass / gyro sample this step).
* ``SUITE`` (N_Q) ``SensorSuite.packed``, constants ``Q_*``: GPS_PER, CMP_PER, GYR_PER sample
  periods (s); TAU GPS correlation time (s); SGM, SW the Gauss-Markov and white GPS sigmas (m);
  SV velocity noise (m/s); SC compass noise (rad); CI, SI cos and sin of the inclination; SG
  gyro white sigma (rad/s); QB bias random walk (rad/s/sqrt(s)); LG, LC, LY the GPS, compass
  and gyro latencies in control steps.

``NavigationFilter`` (``ekf.py``):

* ``EKF_STATE`` (NX), constants ``X_*``: [x, y, psi, u, v, r, b_r] (m, rad, m/s, rad/s).
* ``EKF_CONSTANTS`` (N_C) ``NavigationFilter.consts``, constants ``C_*``: DT step (s); RGPS,
  RVEL, RCMP, RGYR measurement variances; LGPS, LCMP latencies (s); Q (NX) process noise
  densities; P0 (NX) initial variances.
* ``ESTIMATE`` (N_E) the estimate buffer, constants ``E_*``: STATE (12) in the simulator's state
  layout; BIAS the gyro yaw-rate bias (rad/s); PSTD the position standard deviation (m).
"""

from __future__ import annotations

from ..physics.layout import Layout, scalars

VEHICLE = Layout("V_", (*scalars("T0 NGPS NCMP NGYR TGPS TBIAS"), ("GM", 2), ("BIAS", 3)), "N_V")
VEHICLE.export(globals())
MEASUREMENT = Layout("M_", (("GPS", 2), *scalars("SOG COG COMPASS"), ("GYRO", 3)), "N_M")
MEASUREMENT.export(globals())
FLAGS = Layout("F_", scalars("VALID FIX CMP GYRO"), "N_F")
FLAGS.export(globals())
SUITE = Layout("Q_", scalars("GPS_PER CMP_PER GYR_PER TAU SGM SW SV SC CI SI SG QB LG LC LY"), "N_Q")
SUITE.export(globals())
EKF_STATE = Layout("X_", scalars("X Y PSI U V R B"), "NX")
EKF_STATE.export(globals())
EKF_CONSTANTS = Layout("C_", (*scalars("DT RGPS RVEL RCMP RGYR LGPS LCMP"), ("Q", EKF_STATE.size),
                              ("P0", EKF_STATE.size)), "N_C")
EKF_CONSTANTS.export(globals())
ESTIMATE = Layout("E_", (("STATE", 12), *scalars("BIAS PSTD")), "N_E")
ESTIMATE.export(globals())

__all__ = ["VEHICLE", "MEASUREMENT", "FLAGS", "SUITE", "EKF_STATE", "EKF_CONSTANTS", "ESTIMATE",
           *VEHICLE.constants(), *MEASUREMENT.constants(), *FLAGS.constants(), *SUITE.constants(),
           *EKF_STATE.constants(), *EKF_CONSTANTS.constants(), *ESTIMATE.constants()]
