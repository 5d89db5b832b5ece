"""Layouts (``physics/layout.py``) of the per-vehicle sea data read by the compiled kernel; each
constant ``S_*``, ``W_*``, ``ENV_*``, ``CP_*`` is generated from the declarations below.

``sea`` vector (N_SEA,) per vehicle, set at reset:
    S_MODEL   wave model: WAVE_CALM (no waves), WAVE_FILTER (eq. 10), WAVE_SPECTRAL
    S_W0      peak frequency w0 (rad/s)
    S_LAMBDA  eq. 10's damping ratio lambda (-)
    S_M0      elevation variance m0 = Hs^2 / 16 (m^2)
    S_DIR     mean direction the waves travel toward, NED (rad)
    S_K       peak wavenumber w0^2 / g (rad/m)
    S_NCOMP   number of harmonic components in use (spectral model)

``wave`` state (N_WAVE,) per vehicle, advanced by the kernel:
    W_Z1, W_Z2   quadrature and in-phase elevation at the hull (m): zeta = W_Z2
    W_DELTA      slow drift modulation delta in [-1, 1] (-)
    W_TIME       the sea's clock (s)
    W_UN, W_UE, W_WD   water particle velocity at the hull, NED (m/s), used by the
                 relative-velocity damping and added-mass Coriolis terms
    W_KFK        the Froude-Krylov roll moment of the waves (N m); the dynamics take the roll
                 righting moment about the wave's effective slope phi_w = W_KFK / C44
    W_UNL, W_UEL, W_WDL   the water velocity averaged over the waterline length (NED, m/s; v3's
                 ``water_velocity_at="waterline_mean"``), W_KFKL a copy of W_KFK after them, so
                 that [W_UNL, W_KFKL] is the dynamics' ``water`` as [W_UN, W_KFK] is
    W_LP1, W_LP2 filter model: the low-passed quadrature and in-phase elevation (m) that
                 drive its loads (``filter.py``)
    W_PSI_X      heading at which the components' excitation was last interpolated (rad; NaN:
                 never), W_DFX, W_DFY the mean drift force in body axes there (N)

``environment`` (N_ENV,) per vehicle: the means set after reset, their slow variation advanced
by the kernel:
    ENV_CUR_U, ENV_CUR_DIR     mean ocean current: speed (m/s) and the direction it flows toward (rad)
    ENV_WIND_U, ENV_WIND_DIR   mean wind at the windage height: speed (m/s) and the direction it
                               blows toward (rad; the meteorological "from" direction + pi)
    ENV_CUR_DU, ENV_CUR_DA     slow variation of the current: relative speed deviation (-) and
                               direction deviation (rad), bounded Gauss-Markov (``current.py``)
    ENV_GUST                   relative wind-speed deviation of the gusts (-), Gauss-Markov (``wind.py``)

``comp`` table (N, N_CP, n_components) per vehicle, one column per harmonic component and one
row per field, so each field is contiguous over the components (the filter model uses
column 0 for the peak frequency):
    CP_W, CP_K        frequency (rad/s) and deep-water wavenumber w^2 / g (rad/m)
    CP_CMU, CP_SMU    cos and sin of its direction mu (travelling toward, NED)
    CP_MU             mu itself (rad), for the heading-grid lookup
    CP_A, CP_EPS      amplitude (m) and phase (rad)
    CP_J, CP_FW       index and weight of w in the database's frequency grid
    CP_DRIFT          mean drift force per metre of facing waterline, 1/2 rho g a^2 R (1 - e^{-2kT}) (N/m)
    CP_DECAY          orbital velocity depth factor e^{-k T / 2} at half the draft (-)
    CP_LMEAN          its waterline-length mean sin(z) / z, z = k L cos(beta) / 2, at the heading
                      W_PSI_X (-; set only with ``water_velocity_at="waterline_mean"``, else 0)
    CP_X .. CP_X+11   excitation X_i(w, beta) per unit amplitude at the heading W_PSI_X,
                      real parts (6) then imaginary parts (6); the roll entries exclude the
                      Froude-Krylov part, which is in CP_X+12 (real) and CP_X+13 (imaginary)
    CP_AC, CP_AS      scratch: a cos(theta) and a sin(theta) of the latest sample
"""

from __future__ import annotations

from ..layout import Layout, scalars

WAVE_CALM, WAVE_FILTER, WAVE_SPECTRAL = 0, 1, 2
WAVE_MODELS = ("filter", "spectral")
N_HX = 14  # columns of the database table the kernel reads (see ``BatchSimulator``)


SEA = Layout("S_", scalars("MODEL W0 LAMBDA M0 DIR K NCOMP"), "N_SEA")
SEA.export(globals())
WAVE = Layout("W_", scalars("Z1 Z2 DELTA TIME UN UE WD KFK UNL UEL WDL KFKL LP1 LP2 PSI_X DFX DFY"), "N_WAVE")
WAVE.export(globals())
ENVIRONMENT = Layout("ENV_", scalars("CUR_U CUR_DIR WIND_U WIND_DIR CUR_DU CUR_DA GUST"), "N_ENV")
ENVIRONMENT.export(globals())
COMPONENTS = Layout("CP_", (*scalars("W K CMU SMU MU A EPS J FW DRIFT DECAY LMEAN"), ("X", N_HX),
                            *scalars("AC AS")), "N_CP")
COMPONENTS.export(globals())

__all__ = ["WAVE_CALM", "WAVE_FILTER", "WAVE_SPECTRAL", "WAVE_MODELS", "N_HX", "SEA", "WAVE", "ENVIRONMENT",
           "COMPONENTS", *SEA.constants(), *WAVE.constants(),
           *ENVIRONMENT.constants(), *COMPONENTS.constants()]
