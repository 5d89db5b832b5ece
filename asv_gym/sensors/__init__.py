"""Navigation sensors and the navigation filter that estimates the state from them: not hull physics.

* ``config.py``  ``SensorConfig`` (GPS u-blox NEO-7, compass HMC5883L, gyro MPU-6050 class, each
                 value with its source), ``SENSOR_PRESETS`` ("ideal", "paper", "rtk"), ``get_sensor_config``
* ``gps.py``     the GPS: Gauss-Markov position error, position and SOG/COG samples
* ``compass.py`` the uncompensated magnetic compass and its tilt error
* ``gyro.py``    the rate gyro: bias random walk and white noise
* ``suite.py``   ``SensorSuite``: batched, seeded measurements of the three with update rates and
                 latencies (one compiled kernel)
* ``ekf.py``     ``NavigationFilter`` (EKF over [x, y, psi, u, v, r, b_r], vectorised over vehicles)
                 and ``estimated_state``
* ``layout.py``  the packed buffers of the suite and the filter

How an env builds its observation from the estimate (the observation layout and
``decode_observation`` stay unchanged): per control step, after the simulator step::

    meas = suite.measure(sim.state, time_s)          # true state (N, 12), time (N,)
    est = nav.update(meas)                           # estimate dict
    state_hat = estimated_state(est)                 # (N, 12) in the simulator's layout
    # observe from state_hat instead of sim.state: errors to the reference, u v w, p q r, roll,
    # pitch and the preview all come from the estimate; the actuator states stay the commanded
    # ones (known to the autopilot); info keeps the true errors and adds meas / est entries.

and at each vehicle's reset: ``suite.reset(i, np_random)`` then ``nav.reset(i, initial_estimate)``
(the start pose, e.g. the true initial state, or one built from a first measurement). With the
``"ideal"`` preset ``estimated_state(nav.update(suite.measure(s, t)))`` equals ``s`` exactly, so the
env without sensors and with ``"ideal"`` give the same observation bit for bit.
"""

from .compass import compass_heading_uncompensated
from .config import SENSOR_PRESETS, SensorConfig, get_sensor_config
from .ekf import FilterTuning, NavigationFilter, estimated_state
from .suite import SensorSuite

__all__ = ["SensorConfig", "SENSOR_PRESETS", "get_sensor_config", "SensorSuite", "NavigationFilter", "FilterTuning",
           "estimated_state", "compass_heading_uncompensated"]
