"""sonobot: autonomous robotic ultrasound imaging trained by reinforcement learning."""

__version__ = "0.1.0"
