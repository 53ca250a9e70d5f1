"""scripts/shadow_label_gap.py: the label gap per phase and, with --per-rollout, per axis."""

from tests.study.recipes.shadow_rollout import TASK, short_press_rollout

from .helpers import load_script


def test_both_tables_print_and_a_missing_input_is_refused_before_printing(tmp_path, capsys) -> None:
    path = short_press_rollout(tmp_path / "pump_bottle_000003.mcap")
    script = load_script("shadow_label_gap")
    assert script.main([str(path), "--task", TASK]) == 0
    plain = capsys.readouterr().out
    assert plain.startswith("1 rollouts") and "| rollout |" not in plain
    assert script.main([str(path), "--task", TASK, "--per-rollout"]) == 0
    both = capsys.readouterr().out
    assert both.startswith(plain.rstrip("\n")) and "| rollout |" in both and path.name in both
    assert script.main([str(path), str(tmp_path / "nothing"), "--task", TASK]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "nothing" in captured.err
