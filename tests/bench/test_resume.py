"""Kill tests: a tiny training SIGKILLed (once inside a checkpoint write) and resumed loses and
repeats no log row, its final checkpoint loads, and a copy of it resumes in its own folder."""

from sonobot.bench.resume import kill_and_resume


def test_a_killed_run_resumes_with_every_row_once(tmp_path):
    res = kill_and_resume(tmp_path, kills=2, steps=96, seed=3, compare=False)
    assert [k["in_checkpoint_write"] for k in res["kill_log"]] == [False, True]
    assert res["lost_rows"] == 0 and res["duplicated_rows"] == 0
    assert res["rows_checked"]["curves.csv"] > 0  # the first kill came after a checkpoint: rows were at stake
    assert res["final_loads"] and res["final_checkpoint"] == "step_96"
    assert res["copy_resumes_in_place"] is True
    assert res["wall_time_rows"] >= 1 and res["train_wall_s"] > 0
    assert not list((tmp_path / "run" / "checkpoints").glob("*.partial"))  # the cut checkpoint was cleared
