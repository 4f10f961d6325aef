"""``sonobot bench sr``: milliseconds per frame of the state encoder S_t = [S^I_t, S^R_t].

Times the frozen encoder of an SR checkpoint (default: the shipped one) on uint8 camera
frames laid out as the env hands them over (H, W, 3 -> a channels-first view), with one
torch thread (as in a vectorized env worker), at batch 1 (one camera frame per control
step, the real-time case) and batched, and at batch 1 with two threads (one process alone
on the machine). Each figure is the median of ``--repeats`` runs of
:func:`sonobot.representation.models.measure_state_encoder_ms`; ``reference_ms`` times the
layer-by-layer path for comparison. The goal is <= 1 ms per frame.
"""

from __future__ import annotations

import statistics

import torch

from sonobot.utils.timing import add_bench_arguments, machine, write_json

BATCHES = (1, 2, 64)
"""Batch sizes timed: one frame, the two envs of `sonobot train --envs 2`, a large batch."""


def add_arguments(parser) -> None:
    add_bench_arguments(parser, default_repeats=5)
    parser.add_argument("--checkpoint", default=None, help="SR checkpoint (default: the shipped src/sonobot/pretrained/sr.pt)")


class _Reference:
    """The layer-by-layer path of a state encoder, callable like the encoder."""

    def __init__(self, encoder) -> None:
        self.config = encoder.config
        self.encoder = encoder

    def __call__(self, images):
        return self.encoder.reference(images)


def run(args) -> int:
    from sonobot.agents.policy import PRETRAINED_DIR
    from sonobot.representation.checkpoint import as_sr_model
    from sonobot.representation.models import measure_state_encoder_ms

    repeats = int(args.repeats)
    if repeats < 1:
        raise ValueError(f"--repeats must be >= 1, got {repeats}")
    path = args.checkpoint or str(PRETRAINED_DIR / "sr.pt")
    encoder = as_sr_model(path).state_encoder()
    def median_ms(enc, batch: int) -> float:
        return statistics.median(measure_state_encoder_ms(enc, batch_size=batch) for _ in range(repeats))

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        fast = {b: median_ms(encoder, b) for b in BATCHES}
        reference = {b: median_ms(_Reference(encoder), b) for b in BATCHES}
        torch.set_num_threads(2)  # one process alone on two cores (a single robot, the demo)
        two_threads = {"fused": median_ms(encoder, 1), "reference": median_ms(_Reference(encoder), 1)}
    finally:
        torch.set_num_threads(threads)
    print(f"state encoder of {path} (1 torch thread, medians of {repeats} runs), ms per frame")
    print(f"{'batch':>6}{'fused':>10}{'reference':>12}")
    for b in BATCHES:
        print(f"{b:>6}{fast[b]:>10.3f}{reference[b]:>12.3f}")
    print(f"batch 1 with 2 threads: fused {two_threads['fused']:.3f}, reference {two_threads['reference']:.3f}")
    print(f"batch 1: {fast[1]:.3f} ms  (goal <= 1 ms)")
    write_json(
        args.json,
        {
            "checkpoint": path,
            "threads": 1,
            "ms_per_frame": {str(b): round(v, 4) for b, v in fast.items()},
            "reference_ms_per_frame": {str(b): round(v, 4) for b, v in reference.items()},
            "batch1_2threads_ms": {k: round(v, 4) for k, v in two_threads.items()},
            "repeats": repeats,
            "machine": machine(),
        },
    )
    return 0
