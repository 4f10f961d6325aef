"""Prototype v5: the scan along the array keeps (at least) `xfloor` of its size until a view
(mean of three steps) reached `peak` within the last period."""
import math
import numpy as np
from sonobot.agents.search import USSearch


class V5(USSearch):
    def __init__(self, config=None, peak=0.75, xfloor=1.0, **kw):
        self.peak, self.xfloor = peak, xfloor
        super().__init__(config, **kw)

    def set_point(self, t):
        c = self.config
        amp = self.amplitude()
        s = [v for _, v in self._window]
        best = np.convolve(s, np.ones(3) / 3.0, mode="valid").max() if len(s) >= 3 else 0.0
        ax = amp if best >= self.peak else max(amp, self.xfloor)
        phase = 2.0 * math.pi * (t - self._t0) / c.period_s
        scan = np.array([c.amplitude_mm[0] * ax * math.sin(phase), self.growth(t) * c.amplitude_mm[1] * amp * math.sin(self._phase_y)])
        return self.centre + 1e-3 * scan
