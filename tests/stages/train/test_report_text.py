from stages.train.report import _left_out


def test_the_left_out_line_reads_as_a_sentence() -> None:
    assert _left_out({"count": 0, "by_reason": {}}) == "No episode was left out."
    assert _left_out({"count": 1, "by_reason": {"no_cue": 1}}) == "1 episode was left out: 1 no_cue."
    three = _left_out({"count": 3, "by_reason": {"too_long": 1, "no_cue": 2}})
    assert three == "3 episodes were left out: 2 no_cue, 1 too_long."
