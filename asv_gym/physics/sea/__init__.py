"""The sea: wave spectra, the two wave models, mean drift and the named sea states.

Each physical effect has its own file, so a reader finds it by name:

* ``spectra.py``   frequency spectra (modified PM, JONSWAP), their sampling into harmonic
                   components, cos-2s directional spreading
* ``states.py``    WMO sea-state codes 0-6 and the paper's two experiment-day presets; drawing
                   one realisation from the env's seeded generator
* ``filter.py``    the paper's eq. 10 (``wave_model="filter"``)
* ``loads.py``     first-order wave loads, elevation and water velocity at the hull, from the
                   hull's hydrodynamic database (``wave_model="spectral"`` and ``"filter"``)
* ``drift.py``     second-order mean drift and its slow variation
* ``current.py``   the ocean current and its slow variation
* ``wind.py``      wind loads on the windage, gusts, the wind of a developed sea
* ``layout.py``    the kernel's per-vehicle sea, wave, environment (current, wind, gust) and
                   harmonic-component buffers

The hull's side of the wave-body problem (geometry, hydrostatics, the BEM database) lives in
``physics/hull/``; the time stepping that joins them in ``physics/simulator.py``.
"""

from .layout import WAVE_MODELS
from .spectra import DEFAULT_SPREADING_S, SPECTRA, jonswap_spectrum, pm_spectrum, spectrum
from .states import SEA_STATE_NAMES, SEA_STATES, SeaRealisation, SeaState, get_sea_state, sample_sea

__all__ = ["WAVE_MODELS", "SPECTRA", "DEFAULT_SPREADING_S", "pm_spectrum", "jonswap_spectrum", "spectrum",
           "SEA_STATE_NAMES", "SEA_STATES", "SeaRealisation", "SeaState", "get_sea_state", "sample_sea"]
