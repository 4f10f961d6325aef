"""sonobot: autonomous robotic ultrasound imaging trained by reinforcement learning.

Importing the package registers the Gymnasium environments (``sonobot.env.ENV_IDS``).
"""

__version__ = "0.1.0"

from sonobot import env as _env  # noqa: E402,F401  (registers the environment ids)
