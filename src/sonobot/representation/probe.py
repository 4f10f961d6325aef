"""Linear probes: how much of a quantity a representation holds, as held-out R².

Ridge regression in closed form (numpy), features standardized on the training rows; the
penalty is chosen on a held-out part of the training groups (episodes), never on the test
rows.

>>> rng = np.random.default_rng(0)
>>> X = rng.normal(size=(400, 5)); Y = X @ rng.normal(size=(5, 2)) + 0.01 * rng.normal(size=(400, 2))
>>> groups = np.repeat(np.arange(40), 10)
>>> r2 = ridge_probe(X[:300], Y[:300], X[300:], Y[300:], groups[:300])["r2"]
>>> bool(np.all(np.array(r2) > 0.99))
True
"""

from __future__ import annotations

import numpy as np

LAMBDAS: tuple[float, ...] = (1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0)
"""Ridge penalties tried, per training row (the penalty is λ · n · ‖W‖²)."""


def r2_score(y_true: np.ndarray, y_pred: np.ndarray) -> np.ndarray:
    """Coefficient of determination per column (1 - SS_res / SS_tot); NaN where the true
    values are constant (R² is undefined there)."""
    y_true = np.asarray(y_true, dtype=np.float64).reshape(len(y_true), -1)
    y_pred = np.asarray(y_pred, dtype=np.float64).reshape(len(y_pred), -1)
    if y_true.shape != y_pred.shape:
        raise ValueError(f"y_pred must have the shape of y_true {y_true.shape}, got {y_pred.shape}")
    ss_res = ((y_true - y_pred) ** 2).sum(axis=0)
    ss_tot = ((y_true - y_true.mean(axis=0)) ** 2).sum(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ss_tot > 1e-12 * len(y_true), 1.0 - ss_res / ss_tot, np.nan)


class Ridge:
    """Ridge regression on standardized features: ``Ridge(lam).fit(X, Y).predict(X2)``."""

    def __init__(self, lam: float) -> None:
        if not (np.isfinite(lam) and lam >= 0):
            raise ValueError(f"lam must be finite and >= 0, got {lam!r}")
        self.lam = float(lam)

    def fit(self, X: np.ndarray, Y: np.ndarray) -> Ridge:
        X = np.asarray(X, dtype=np.float64)
        Y = np.asarray(Y, dtype=np.float64).reshape(len(X), -1)
        self.mu, self.sd = X.mean(axis=0), X.std(axis=0) + 1e-8
        self.y_mean = Y.mean(axis=0)
        Xs = (X - self.mu) / self.sd
        A = Xs.T @ Xs + self.lam * len(X) * np.eye(X.shape[1])
        self.W = np.linalg.solve(A + 1e-10 * np.eye(X.shape[1]), Xs.T @ (Y - self.y_mean))
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        return ((np.asarray(X, dtype=np.float64) - self.mu) / self.sd) @ self.W + self.y_mean


def _score(r2: np.ndarray) -> float:
    finite = r2[np.isfinite(r2)]
    return float(finite.mean()) if finite.size else -np.inf


def fit_probe(X_train: np.ndarray, Y_train: np.ndarray, X_test: np.ndarray, groups_train: np.ndarray, lambdas: tuple[float, ...] = LAMBDAS) -> tuple[np.ndarray, float]:
    """(prediction for X_test, λ) of ridge from X to Y fit on the training rows.

    The penalty is the one with the best mean R² on the last fifth of the training groups
    when fit on the rest; the final fit uses all training rows.
    """
    groups_train = np.asarray(groups_train)
    if len(groups_train) != len(X_train):
        raise ValueError(f"groups_train must have one entry per training row ({len(X_train)}), got {len(groups_train)}")
    unique = np.unique(groups_train)
    n_inner = max(1, len(unique) // 5)
    best = lambdas[len(lambdas) // 2]
    if len(unique) >= 2:
        inner = np.isin(groups_train, unique[-n_inner:])
        scores = [_score(r2_score(Y_train[inner], Ridge(lam).fit(X_train[~inner], Y_train[~inner]).predict(X_train[inner]))) for lam in lambdas]
        best = lambdas[int(np.argmax(scores))]
    return Ridge(best).fit(X_train, Y_train).predict(X_test), best


def r2_list(y_true: np.ndarray, y_pred: np.ndarray) -> list[float | None]:
    """Per-column R² rounded for JSON (NaN -> None)."""
    return [None if not np.isfinite(v) else round(float(v), 4) for v in r2_score(y_true, y_pred)]


def ridge_probe(X_train: np.ndarray, Y_train: np.ndarray, X_test: np.ndarray, Y_test: np.ndarray, groups_train: np.ndarray, lambdas: tuple[float, ...] = LAMBDAS) -> dict:
    """Fit ridge from X to Y on the training rows (:func:`fit_probe`), report per-column R²
    on the test rows: ``{"r2": [...], "lambda": λ}`` (NaN R² -> None for JSON)."""
    prediction, best = fit_probe(X_train, Y_train, X_test, groups_train, lambdas)
    return {"r2": r2_list(Y_test, prediction), "lambda": best}


MLP_EPOCHS = 60
"""Passes over the training rows of :func:`mlp_probe` (Adam, lr 1e-3, minibatches of 256)."""


def mlp_probe(X_train: np.ndarray, Y_train: np.ndarray, stats: np.ndarray | None = None, scale: float = 1.0, epochs: int = MLP_EPOCHS,
              seed: int | None = 0):
    """A nonlinear probe: an MLP (two hidden layers of 256, ReLU) fit by mean squared error from
    X to Y / `scale` on the training rows, features standardized by the mean and std of `stats`
    (default: the training rows). Returns the function that predicts Y from other rows. A
    policy reads its state through such a network, so this bounds what it can read better
    than a linear probe does. `seed` seeds torch's initialization and the minibatch order
    (None: the caller has seeded torch, and the order uses seed 0).
    """
    import torch
    import torch.nn.functional as F
    from torch import nn

    X_train = np.asarray(X_train)
    Y_train = np.asarray(Y_train, dtype=np.float64).reshape(len(X_train), -1)
    if not np.isfinite(Y_train).all():
        raise ValueError("Y_train must be finite (drop the rows without a label)")
    if len(X_train) < 2:
        raise ValueError(f"mlp_probe needs at least 2 training rows, got {len(X_train)}")
    if not (isinstance(epochs, int) and epochs >= 1):
        raise ValueError(f"epochs must be a whole number >= 1, got {epochs!r}")
    if not (np.isfinite(scale) and scale > 0):
        raise ValueError(f"scale must be a positive number, got {scale!r}")
    if seed is not None:
        torch.manual_seed(seed)
    stats = X_train if stats is None else np.asarray(stats)
    mean, std = stats.mean(axis=0), stats.std(axis=0) + 1e-6
    x = torch.from_numpy(((X_train - mean) / std).astype(np.float32))
    y = torch.from_numpy((Y_train / scale).astype(np.float32))
    net = nn.Sequential(nn.Linear(x.shape[1], 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(), nn.Linear(256, y.shape[1]))
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-5)
    rng = np.random.default_rng(0 if seed is None else seed)
    for _ in range(epochs):
        for b in np.array_split(rng.permutation(len(x)), max(1, len(x) // 256)):
            loss = F.mse_loss(net(x[b]), y[b])
            opt.zero_grad()
            loss.backward()
            opt.step()

    @torch.no_grad()
    def predict(X: np.ndarray) -> np.ndarray:
        return net(torch.from_numpy(((np.asarray(X) - mean) / std).astype(np.float32))).numpy().astype(np.float64) * scale

    return predict
