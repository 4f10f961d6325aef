"""What a person looks at: the labelled episode video (:mod:`sonobot.viz.video`), its drawing
helpers (:mod:`sonobot.viz.canvas`), the per-step traces and run folders written for
``sonobot report`` (:mod:`sonobot.viz.record`) and the report's plots (:mod:`sonobot.viz.plots`).
Everything here is for display: nothing is fed back to a policy."""
