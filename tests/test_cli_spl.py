"""The spl command: multi-source total per Eq. (14), the cos(theta) directivity of Eq. (10), the sweep files."""

import json

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from vibroacoustic.acoustics import paper_spl_db
from vibroacoustic.cli import main
from vibroacoustic.model import Fault, Scenario, simulate

SC = ["--fault", "outer", "--fault-size-mm", "3", "--duration-s", "0.6", "--transient-s", "0.3"]


def test_levels_total_and_directivity(capsys):
    assert main(["spl", *SC, "--mic", "1", "--mic", "1:60", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    m0, m60 = out["microphones"]
    for m in (m0, m60):
        lv = m["spl_db"]
        total = 10 * np.log10(sum(10 ** (lv[s] / 10) for s in ("inner", "outer", "pedestal")))  # Eq. (14)
        assert_allclose(lv["total"], total, atol=1e-9)
    # Eq. (10): A is proportional to cos(theta), so 60 deg is 20 lg(1/2) = -6.02 dB below 0 deg for every source
    assert_allclose(m60["spl_db"]["total"] - m0["spl_db"]["total"], 20 * np.log10(0.5), atol=1e-9)
    r = simulate(Scenario(fault=Fault("outer", 3e-3), duration=0.6, transient=0.3), progress=False)
    assert_allclose(m0["spl_db"]["total"], paper_spl_db(r), atol=1e-9)


def test_sweep_files(tmp_path, capsys):
    prefix = tmp_path / "fig3"
    assert main(["spl", *SC, "--sweep", str(prefix)]) == 0
    df = pd.read_csv(f"{prefix}.csv")
    assert sorted(df["source"].unique()) == ["inner", "outer", "pedestal", "total"]
    assert df.groupby("source").size().eq(20).all()
    # every distance's total is the Eq. (14) power sum of its three sources, and the sweep passes through 1 m,
    # where it must give the level simulate + paper_spl_db give there (the grid's 1 m is 1 - 1e-16: 1e-9 dB)
    lv = df.pivot(index="distance_m", columns="source", values="spl_db")
    total = 10 * np.log10(sum(10 ** (lv[s] / 10) for s in ("inner", "outer", "pedestal")))
    assert_allclose(lv["total"], total, atol=1e-9)
    r = simulate(Scenario(fault=Fault("outer", 3e-3), duration=0.6, transient=0.3), progress=False)
    at_1m = lv["total"].iloc[np.argmin(np.abs(lv.index.to_numpy() - 1.0))]
    assert_allclose(at_1m, paper_spl_db(r), atol=1e-9)
    assert (tmp_path / "fig3.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # a PNG file, as named


@pytest.mark.parametrize("bad", [["--mic", "0.01"], ["--mic", "-1"], ["--mic", "x"], ["--sweep", "/nonexistent/x"]])
def test_bad_input_exit_2(bad, capsys):
    with pytest.raises(SystemExit) as exc:  # argparse errors exit directly, InputError returns 2
        raise SystemExit(main(["spl", *SC, *bad]))
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "error" in err
