"""`tribots behaviors --tree` and `--replay`: the example tree and the course of Figure 10."""

from tribots.cli import main


def test_tree_and_replay(capsys):
    assert main(["behaviors", "--tree"]) == 0
    out = capsys.readouterr().out
    assert "AttackerStrategy" in out and "TurnToMiddle {interruptible}" in out and "[*] intention" in out
    assert main(["behaviors", "--replay"]) == 0
    out = capsys.readouterr().out
    assert "AttackerStrategy > WingAttack > Kick" in out
    last = out.strip().split("== ")[-1]
    assert last.startswith("(e) kicked") and "+Patrol" in last and "-Kick" in last and "-WingAttack" in last
