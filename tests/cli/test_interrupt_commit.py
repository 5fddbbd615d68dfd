"""Ctrl-C during or right after the commit of a new set: one line saying it is complete, 130.

The interrupt is raised by the process itself (``signal.raise_signal``) inside the
first rename of the commit, where SIGINT is held back: it arrives once the set is
in place. It used to be dropped there (the command went on and exited 0, the
user's Ctrl-C ignored), and one arriving just after the commit was reported as
"nothing was written" (simulate) or "the earlier set is as it was" (campaign,
whose journal then stayed and refused the next --out).
"""

from __future__ import annotations

import json
import os
import signal

import pytest
from cli_checks import one_line

import hctctrl.sim.outputs as outputs
from hctctrl.cli import main


def _ctrl_c_in_the_first_rename(monkeypatch) -> None:
    real = os.replace
    calls = []

    def replace(src, dst):
        if not calls:
            signal.raise_signal(signal.SIGINT)  # held back by the commit until its end
        calls.append(dst)
        return real(src, dst)

    monkeypatch.setattr(outputs.os, "replace", replace)


def _ctrl_c_after_the_commit(monkeypatch) -> None:
    real = outputs.replace_set

    def replace_set(*args, **kwargs):
        real(*args, **kwargs)
        signal.raise_signal(signal.SIGINT)

    monkeypatch.setattr(outputs, "replace_set", replace_set)


@pytest.mark.parametrize("when", [_ctrl_c_in_the_first_rename, _ctrl_c_after_the_commit])
def test_simulate_says_the_new_set_is_complete(tmp_path, capsys, monkeypatch, when):
    out = tmp_path / "o"
    when(monkeypatch)
    assert main(["simulate", "--duration", "0.05", "--cables", "--no-figures",
                 "--no-progress", "--out", str(out)]) == 130
    line = one_line(capsys.readouterr().err.strip().splitlines()[-1])
    assert line == (f"hctctrl simulate: error: interrupted after the new set was written; it is "
                    f"complete in {str(out)!r} (summary.json and 1 other file)")
    assert json.loads((out / "summary.json").read_text())["hct"]["status"] == "completed"
    assert (out / "log_hct.npz").stat().st_size > 0


@pytest.mark.parametrize("when", [_ctrl_c_in_the_first_rename, _ctrl_c_after_the_commit])
def test_campaign_says_the_set_is_complete_and_drops_its_journal(tmp_path, capsys,
                                                                 monkeypatch, when):
    out = tmp_path / "c"
    argv = ["campaign", "--runs", "1", "--duration", "0.2", "--no-figures", "--no-progress",
            "--out", str(out)]
    with monkeypatch.context() as m:
        when(m)
        assert main(argv) == 130
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line.startswith(f"hctctrl campaign: error: interrupted after the new set was "
                           f"written; it is complete in {str(out)!r} (campaign.json and ")
    assert json.loads((out / "campaign.json").read_text())["runs"] == 1
    assert not (out / "campaign.partial.jsonl").exists()  # the set is whole: no resume needed
    assert main(argv) == 0  # and the next campaign into the folder is not refused


def test_an_earlier_commands_set_is_not_taken_for_this_ones(tmp_path, capsys, monkeypatch):
    """main() forgets the sets of an earlier call in the same process."""
    out = tmp_path / "o"
    assert main(["simulate", "--duration", "0.05", "--cables", "--no-figures",
                 "--no-progress", "--out", str(out)]) == 0

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(outputs, "write_outputs", interrupt)
    monkeypatch.setattr("hctctrl.sim.runner.write_outputs", interrupt)
    assert main(["simulate", "--duration", "0.05", "--cables", "--no-figures",
                 "--no-progress", "--out", str(out)]) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        f"hctctrl simulate: error: interrupted; nothing was written, the outputs in "
        f"{str(out)!r} are those of before")
