"""Prototype v4: the scan's set-point speed is capped (the Lissajous traversed slower when large)."""
import sys, json, math, numpy as np
from sonobot.agents.search import USSearch, SearchConfig

class V4(USSearch):
    def __init__(self, config=None, vmax=25.0, mode="both", **kw):
        self.vmax, self.mode = vmax, mode
        super().__init__(config, **kw)
    def _restart(self):
        super()._restart(); self._phase = 0.0; self._tp = None
    def set_point(self, t):
        c = self.config
        if self._tp is None or t < self._tp:
            self._phase, self._tp = 0.0, t
        ax = self.amplitude() * c.amplitude_mm[0]
        ay = self.amplitude() * self.growth(t) * c.amplitude_mm[1]
        rate = 2 * math.pi / c.period_s
        if self.mode == "grow":
            if not hasattr(self, "_py"): self._py = 0.0
            if self._phase == 0.0: self._py = 0.0
            dtt = t - self._tp
            self._phase += rate * dtt; self._py += 2 * rate * dtt / self.growth(t) ** self.vmax; self._tp = t
            return self.centre + 1e-3 * np.array([ax * math.sin(self._phase), ay * math.sin(self._py)])
        peak = math.hypot(ax * rate, 2 * ay * rate) if self.mode == "both" else 2 * ay * rate
        k = min(1.0, self.vmax / peak) if peak > 0 else 1.0
        self._phase += k * rate * (t - self._tp); self._tp = t
        scan = np.array([ax * math.sin(self._phase), ay * math.sin(2 * self._phase)])
        return self.centre + 1e-3 * scan
