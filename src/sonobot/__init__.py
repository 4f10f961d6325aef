"""sonobot: autonomous robotic ultrasound imaging, learned by PPO or imitation of a privileged controller.

Importing the package first holds numpy's and torch's CPU kernels to the ones every x86-64
machine with AVX2 has, so that a seed repeats its trajectory on another CPU
(:mod:`sonobot.utils.kernels`; before numpy loads, or it comes too late for OpenBLAS), then registers
the Gymnasium environments (``sonobot.env.ENV_IDS``).
"""

__version__ = "0.1.0"

from sonobot.utils.kernels import pin_kernels as _pin_kernels

_pin_kernels()

from sonobot import env as _env  # noqa: E402,F401  (registers the environment ids)
