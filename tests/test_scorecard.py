"""Tests of the reproduction scorecard (runimpact.book.scorecard, runimpact.__main__, studies)."""

from __future__ import annotations

import csv
import json
from pathlib import Path
import subprocess
import sys

import pytest

from runimpact import metrics
from runimpact.book import scorecard
from runimpact.__main__ import main
from runimpact.metrics import Peak
from runimpact.book.scorecard import Entry, Outcome, Study, Target, compute, judge, reproduces
from runimpact.studies import liu_nigg, one_body_models

LN_IDS = ("nl99.hard.impact_peak", "nl99.soft.impact_peak", "nl99.hard.loading_rate",
          "nl99.soft.loading_rate", "ln00.hard.impact_peak", "nl99.hard1.impact_peak",
          "nl99.hard2.impact_peak")
CLAIM_ID = "review.claim.one_body_single_peak"


@pytest.fixture(scope="module")
def targets():
    return scorecard.load_targets()


@pytest.fixture(scope="module")
def entries():
    return compute()


def _csv_ids():
    """Ids of the shared targets file, then of the project's own (the papers'
    inputs, kind ``input``, are read but not scored: not listed)."""
    ids = []
    for path in (scorecard.find_targets(), scorecard.PROJECT_TARGETS):
        with open(path, newline="", encoding="utf-8") as fh:
            ids += [row["id"] for row in csv.DictReader(fh) if row["kind"] != scorecard.INPUT]
    return ids


def _target(published, kind="number", unit="N", id="t.x"):
    return Target(id, "src", "where", "quantity", published, unit, kind, "")


# ------------------------------------------------------------------ completeness


def test_every_target_appears_exactly_once(entries):
    ids = [e.id for e in entries]
    assert ids == _csv_ids()
    assert len(set(ids)) == len(ids)


def test_statuses_valid_and_consistent(entries, targets):
    planned = {t.id: scorecard.planned_chapter(t) for t in targets}
    for e in entries:
        assert e.status in scorecard.ALL_STATUSES, e
        assert e.chapter and e.chapter != "unplanned", e
        if e.status == "not-yet" and e.id not in scorecard.REGISTRY:
            assert e.reproduced is None
            assert e.chapter == planned[e.id]
        elif e.status == "not-yet":
            # A registered study that cannot compare yet says what is missing.
            assert e.chapter == scorecard.REGISTRY[e.id].chapter
            assert "no study yet" not in e.note and len(e.note) > 40, e
        else:
            assert e.id in scorecard.REGISTRY
            assert e.chapter == scorecard.REGISTRY[e.id].chapter
        if e.status in ("claim-holds", "claim-fails"):
            assert isinstance(e.reproduced, bool)
        if e.status == scorecard.ERROR:
            assert e.note.startswith("error:") and e.reproduced is None


def test_registered_ids_are_targets():
    ids = set(_csv_ids())
    registered = {i for s in scorecard.studies() for i in s.ids}
    assert registered <= ids, registered - ids
    assert set(LN_IDS) | {CLAIM_ID} <= registered


def test_planned_chapters(targets):
    chapters = {t.id: scorecard.planned_chapter(t) for t in targets}
    assert "unplanned" not in chapters.values()
    assert chapters["nl99.sweep.fzi_range"] == "liu-nigg"
    assert chapters["ln00.hard.impact_peak"] == "liu-nigg"
    assert chapters["review.fig2.impact_peak"] == "active-models"
    assert chapters[CLAIM_ID] == "one-body"
    assert chapters["wright98.pendulum.setup"] == "shoes"
    assert chapters["wright98.claim.lr_higher_hard"] == "passive-regulation"
    assert chapters["mh09.shoe.slopes"] == "tibial-loading"
    assert chapters["akyy12.objective"] == "pin-linked"


def test_summary_counts(entries):
    counts = scorecard.summary(entries)
    assert sum(counts.values()) == len(entries)
    assert set(scorecard.STATUSES) <= set(counts)
    assert counts["differs"] >= len(LN_IDS)


# ------------------------------------------------------------------ renderers


def test_json_round_trip(entries):
    text = scorecard.to_json(entries)
    data = json.loads(text)
    assert [d["id"] for d in data] == [e.id for e in entries]
    for d in data:
        assert {"id", "published", "reproduced", "unit", "status", "note", "chapter"} <= set(d)
    assert scorecard.from_json(text) == entries


def test_markdown_and_html(entries):
    md = scorecard.to_markdown(entries)
    assert len(md.strip().splitlines()) == len(entries) + 2
    page = scorecard.to_html(entries)
    for e in entries:
        assert f"<code>{e.id}</code>" in page
    assert page.count("<tr data-status=") == len(entries)
    assert scorecard.STATUS_COLOURS["differs"] in page
    hard = next(e for e in entries if e.id == "nl99.hard.impact_peak")
    assert hard.note.split(".")[0] in page  # notes are shown


# ------------------------------------------------------------------ the CLI


def test_cli_json_output_parses(entries):
    proc = subprocess.run([sys.executable, "-m", "runimpact", "scorecard", "--json"],
                          capture_output=True, text=True, timeout=600)
    data = json.loads(proc.stdout)
    assert [d["id"] for d in data] == _csv_ids()
    errors = [d["id"] for d in data if d["status"] == scorecard.ERROR]
    assert proc.returncode == (1 if errors else 0), proc.stderr
    assert errors == [e.id for e in entries if e.status == scorecard.ERROR]


def test_cli_ids_and_targets(tmp_path, capsys):
    path = tmp_path / "targets.csv"
    src = scorecard.find_targets()
    lines = src.read_text(encoding="utf-8").splitlines()
    keep = [lines[0]] + [ln for ln in lines[1:] if ln.startswith(("mh09.shoe.slopes,", "akyy12."))]
    path.write_text("\n".join(keep) + "\n", encoding="utf-8")
    assert main(["scorecard", "--json", "--targets", str(path),
                 "--ids", "mh09.shoe.slopes,akyy12.objective"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [d["id"] for d in data] == ["mh09.shoe.slopes", "akyy12.objective"]
    # akyy12.objective is computed on a real runner, not the triple jump: "differs" by construction
    assert [d["status"] for d in data] == ["not-yet", "differs"]
    assert main(["scorecard", "--targets", str(path)]) == 0
    out = capsys.readouterr().out
    # The project's own targets are always added; count only the rows of the trimmed table.
    mine = {ln.split(",", 1)[0] for ln in keep[1:]}
    status = {}
    for ln in out.splitlines():
        if ln.startswith("| ") and not ln.startswith("| id "):
            cells = [c.strip() for c in ln.strip().strip("|").split("|")]
            status[cells[0]] = cells[5]
    ours = [s for i, s in status.items() if i in mine]
    assert "akyy12.claim.ordering" in status
    assert (ours.count("not-yet"), ours.count("claim-fails"), ours.count("differs")) == (1, 2, 2)
    assert main(["scorecard", "--targets", str(path), "--ids", "no.such.id"]) == 2
    assert main(["scorecard", "--targets", str(tmp_path / "missing.csv")]) == 2


# ------------------------------------------------------------------ computed, not stored


def test_reproduced_is_computed(monkeypatch):
    before = {e.id: e for e in compute(LN_IDS)}
    assert before["nl99.hard.impact_peak"].status == "differs"

    def fake_peak(result):
        return Peak(0.023, 1339.0 if result.model.values()["b"] == 1.38 else 1187.0, 230)

    monkeypatch.setattr(liu_nigg, "fzi_peak", fake_peak)
    after = {e.id: e for e in compute(LN_IDS)}
    assert after["nl99.hard.impact_peak"].reproduced == 1339.0
    assert after["nl99.hard.impact_peak"].status == "reproduced"
    assert after["nl99.soft.impact_peak"].reproduced == 1187.0
    assert after["nl99.hard.impact_peak"].reproduced != before["nl99.hard.impact_peak"].reproduced


def test_each_study_runs_once():
    calls = []
    reg: dict[str, Study] = {}

    @reproduces("a", "b", chapter="demo", registry=reg)
    def both():
        calls.append(1)
        return {"a": 1.0, "b": Outcome(2.0, "two")}

    rows = [_target("1.0", id="a"), _target("2.5", id="b"), _target("true", "claim", "", "c")]
    out = compute(targets=rows, registry=reg)
    assert len(calls) == 1
    assert [e.status for e in out] == ["reproduced", "differs", "not-yet"]
    assert out[1].note.endswith("two")
    compute(["b"], targets=rows, registry=reg)
    assert len(calls) == 2


def test_registry_rejects_conflicts():
    reg: dict[str, Study] = {}
    reproduces("a", chapter="x", registry=reg)(lambda: {"a": 1.0})
    with pytest.raises(ValueError, match="already computed"):
        @reproduces("a", chapter="y", registry=reg)
        def other():
            return {}
    with pytest.raises(ValueError, match="chapter"):
        reproduces("b", chapter="")
    with pytest.raises(ValueError, match="ids"):
        reproduces(chapter="x")


# ------------------------------------------------------------------ failures surface


def test_raising_study_surfaces(caplog):
    reg: dict[str, Study] = {}

    @reproduces("a", "b", chapter="demo", registry=reg)
    def broken():
        raise ZeroDivisionError("boom")

    @reproduces("c", chapter="demo", registry=reg)
    def fine():
        return {"c": 3.0}

    @reproduces("d", chapter="demo", registry=reg)
    def incomplete():
        return {}

    rows = [_target("1", id=i) for i in "abcd"]
    out = {e.id: e for e in compute(targets=rows, registry=reg)}
    for i in "ab":
        assert out[i].status == scorecard.ERROR
        assert out[i].note.startswith("error: ZeroDivisionError: boom")
        assert out[i].reproduced is None
    assert out["c"].status == "differs"
    assert out["d"].status == scorecard.ERROR and "no value" in out["d"].note
    assert scorecard.has_errors(list(out.values()))
    assert scorecard.summary(list(out.values()))[scorecard.ERROR] == 3
    assert "boom" in caplog.text  # the traceback is logged


def test_raising_study_makes_cli_fail(monkeypatch, capsys):
    def broken():
        raise RuntimeError("study failed on purpose")

    monkeypatch.setitem(scorecard.REGISTRY, "nl99.hard.impact_peak",
                        Study("test.broken", broken, ("nl99.hard.impact_peak",), "liu-nigg"))
    assert main(["scorecard", "--json", "--ids", "nl99.hard.impact_peak",
                 "mh09.shoe.slopes"]) == 1
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data[0]["status"] == "error" and "on purpose" in data[0]["note"]
    assert data[1]["status"] == "not-yet"
    assert "nl99.hard.impact_peak" in captured.err


# ------------------------------------------------------------------ the studies


def test_liu_nigg_entries_differ(entries):
    e = {x.id: x for x in entries}
    for i in LN_IDS:
        assert e[i].status == "differs", e[i]
        assert e[i].chapter == "liu-nigg"
        assert "as published" in e[i].note
    assert 800.0 < e["nl99.hard.impact_peak"].reproduced < 1000.0
    assert 550.0 < e["nl99.soft.impact_peak"].reproduced < 800.0
    assert e["ln00.hard.impact_peak"].reproduced == e["nl99.hard.impact_peak"].reproduced
    for i in ("nl99.hard1.impact_peak", "nl99.hard2.impact_peak"):
        assert 700.0 < e[i].reproduced < e["nl99.hard.impact_peak"].reproduced
    for i in ("nl99.hard.loading_rate", "nl99.soft.loading_rate"):
        assert 20.0 < e[i].reproduced < 1000.0
        assert "definition" in e[i].note and "0.1 ms" in e[i].note


def test_liu_nigg_conditions_change_the_named_parameters():
    hard = liu_nigg.ln_model("hard").values()
    for cond, changed in (("hard1", {"k1": 1e3, "c1": 100.0}), ("hard2", {"k2": 2e3, "c2": 250.0})):
        vals = liu_nigg.ln_model(cond).values()
        diff = {k: v for k, v in vals.items() if v != hard[k]}
        assert diff == changed
    soft = liu_nigg.ln_model("soft").values()
    assert {k for k in soft if soft[k] != hard[k]} == {"b", "d"}
    assert all(hard[f"v{i}_0"] == 0.6 for i in range(1, 5))
    with pytest.raises(ValueError, match="condition"):
        liu_nigg.ln_model("medium")


def test_loading_rate_depends_on_grid():
    coarse = liu_nigg.simulate_ln("hard")
    peak = liu_nigg.fzi_peak(coarse)
    fine = liu_nigg.simulate_ln("hard", t_end=peak.time, dt=liu_nigg.DT / 10)

    def rate(r):
        return metrics.loading_rate_max(r.t, r.grf, until=peak.time)

    assert rate(fine) > 1.2 * rate(coarse)
    m = liu_nigg.result_metrics(coarse)
    assert m.gzi_2080 < m.gzi_max


def test_count_peaks_synthetic():
    import numpy as np

    t = np.linspace(0.0, 0.25, 2501)
    half_sine = 1500.0 * np.sin(np.pi * t / 0.25)
    c = one_body_models.count_peaks(t, half_sine)
    assert c.single and not c.impact_and_active
    two = half_sine + 600.0 * np.exp(-((t - 0.02) / 0.006) ** 2)
    c = one_body_models.count_peaks(t, two)
    assert c.n == 2 and c.impact_and_active and not c.single


def test_one_body_claim(entries):
    e = next(x for x in entries if x.id == CLAIM_ID)
    assert e.status == "claim-holds", e.note
    assert e.reproduced is True
    assert "one peak each" in e.note and "impact then active" in e.note


# ------------------------------------------------------------------ status rules


def test_tolerance_rule_numbers():
    t = _target("1339")
    assert scorecard.tolerance("1339") == pytest.approx(26.78)
    assert judge(t, Outcome(1339 * 1.019))[0] == "reproduced"
    assert judge(t, Outcome(1339 * 0.981))[0] == "reproduced"
    assert judge(t, Outcome(1339 * 1.021))[0] == "differs"
    status, value, note = judge(t, Outcome(910.0, "why"))
    assert (status, value) == ("differs", 910.0)
    assert "-32.0 %" in note and note.endswith("why")
    # the published precision wins when coarser than 2 %
    assert scorecard.tolerance("+17") == 0.5
    assert judge(_target("+17"), Outcome(17.45))[0] == "reproduced"
    assert judge(_target("+17"), Outcome(17.55))[0] == "differs"
    assert scorecard.tolerance("1.000") == pytest.approx(0.02)
    # a study may widen the tolerance (plot-read values)
    assert judge(_target("1.95", unit="BW"), Outcome(2.05))[0] == "differs"
    assert judge(_target("1.95", unit="BW"), Outcome(2.05, rtol=0.10))[0] == "reproduced"


def test_tolerance_rule_lists_ranges_claims():
    slopes = _target("50/214/400", unit="kN/m")
    assert judge(slopes, Outcome([50.5, 212.0, 405.0]))[0] == "reproduced"
    assert judge(slopes, Outcome((50.5, 190.0, 405.0)))[0] == "differs"
    assert judge(slopes, Outcome([50.5, 212.0, 405.0]))[1] == [50.5, 212.0, 405.0]
    with pytest.raises(ValueError, match="3 value"):
        judge(slopes, Outcome([50.0, 214.0]))
    assert judge(_target("44->55", unit="kN/s"), Outcome([44.2, 55.5]))[0] == "reproduced"
    angles = _target("8.5/9.9/12.0; 7.6/9.2/10.8", unit="deg")
    assert scorecard.parse_published(angles) == [8.5, 9.9, 12.0, 7.6, 9.2, 10.8]

    rng = _target("1.6-2.3", "range", "BW")
    assert scorecard.parse_published(rng) == (1.6, 2.3)
    assert judge(rng, Outcome((1.61, 2.29)))[0] == "reproduced"
    status, _, note = judge(rng, Outcome((1.0, 2.3)))
    assert status == "differs" and "the ranges overlap" in note
    status, _, note = judge(rng, Outcome((2.5, 3.0)))
    assert status == "differs" and "do not overlap" in note

    claim = _target("true", "claim", "")
    assert judge(claim, Outcome(True))[0] == "claim-holds"
    assert judge(claim, Outcome(False))[0] == "claim-fails"
    with pytest.raises(TypeError):
        judge(claim, Outcome(1.0))
    with pytest.raises(ValueError, match="finite"):
        judge(_target("1339"), Outcome(float("nan")))
    with pytest.raises(ValueError, match="tolerance rule"):
        judge(_target("1339"), Outcome(1339.0, status="reproduced"))
    computed = _target("computed")
    assert scorecard.parse_published(computed) is None
    with pytest.raises(ValueError, match="must decide"):
        judge(computed, Outcome(0.3))
    assert judge(computed, Outcome(0.3, status="reproduced"))[0] == "reproduced"


def test_bad_outcome_is_an_error_entry():
    reg: dict[str, Study] = {}
    reproduces("a", chapter="demo", registry=reg)(lambda: {"a": "not a number"})
    (e,) = compute(targets=[_target("1", id="a")], registry=reg)
    assert e.status == scorecard.ERROR


# ------------------------------------------------------------------ locating the targets


def test_find_targets(tmp_path, monkeypatch):
    shared = tmp_path / "shared"
    shared.mkdir()
    f = shared / scorecard.TARGETS_FILENAME
    f.write_text(",".join(scorecard.TARGET_COLUMNS) + "\nx.y,src,w,q,1,N,number,\n",
                 encoding="utf-8")
    deep = tmp_path / "repo" / "book" / "sub"
    deep.mkdir(parents=True)
    monkeypatch.delenv(scorecard.TARGETS_ENV, raising=False)
    monkeypatch.chdir(deep)
    assert scorecard.find_targets() == f.resolve()
    assert [t.id for t in scorecard.load_targets(project=False)] == ["x.y"]
    assert [t.id for t in scorecard.load_targets()][0] == "x.y"
    other = tmp_path / "other.csv"
    other.write_text(f.read_text(encoding="utf-8"), encoding="utf-8")
    monkeypatch.setenv(scorecard.TARGETS_ENV, str(other))
    assert scorecard.find_targets() == other
    assert scorecard.find_targets(f) == f
    with pytest.raises(FileNotFoundError, match="does not exist"):
        scorecard.find_targets(tmp_path / "nope.csv")
    monkeypatch.setenv(scorecard.TARGETS_ENV, str(tmp_path / "nope.csv"))
    with pytest.raises(FileNotFoundError, match=scorecard.TARGETS_ENV):
        scorecard.find_targets()


def test_find_targets_missing(tmp_path, monkeypatch):
    monkeypatch.delenv(scorecard.TARGETS_ENV, raising=False)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(scorecard, "_repo_root", lambda: tmp_path)
    with pytest.raises(FileNotFoundError, match="--targets"):
        scorecard.find_targets(packaged=False)
    # Outside the repository the package's copy of the shared table is used.
    assert scorecard.find_targets() == scorecard.PACKAGED_SHARED_TARGETS


def _rows(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_packaged_targets_hold_every_shared_row():
    """The package's copy agrees with the shared table row for row (scripts/sync-targets)."""
    shared_path = scorecard.find_targets(packaged=False)
    assert shared_path != scorecard.PACKAGED_SHARED_TARGETS
    shared, packaged = _rows(shared_path), _rows(scorecard.PACKAGED_SHARED_TARGETS)
    assert packaged == shared, (
        "src/runimpact/book/reproduction-targets.csv is out of date with the shared targets "
        "table: run scripts/sync-targets")
    own = _rows(scorecard.PROJECT_TARGETS)
    assert own and not {r["id"] for r in own} & {r["id"] for r in shared}
    # The package's setuptools data include it.
    pyproject = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text(encoding="utf-8")
    assert '"book/*.csv"' in pyproject


def test_targets_without_the_shared_table(tmp_path, monkeypatch):
    """Outside the repository (no ../shared) the scorecard reads every target from the package."""
    in_repo = scorecard.load_targets()
    monkeypatch.delenv(scorecard.TARGETS_ENV, raising=False)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(scorecard, "_repo_root", lambda: tmp_path)
    outside = scorecard.load_targets()
    assert outside == in_repo
    assert scorecard.published("nl99.hard.impact_peak") == scorecard.parse_published(
        scorecard.target("nl99.hard.impact_peak"))


def test_project_targets(tmp_path):
    shared = scorecard.load_targets(project=False)
    both = scorecard.load_targets()
    own = both[len(shared):]
    assert both[:len(shared)] == shared and own
    assert "akyy12.table1.totals" in {t.id for t in own}
    assert not {t.id for t in own} & {t.id for t in shared}
    # A project target is read like a shared one (one source for its published value).
    assert len(scorecard.published("akyy12.table1.totals")) == 9
    assert scorecard.planned_chapter(scorecard.target("akyy12.table1.totals")) == "pin-linked"
    # Ids are unique across the two files.
    head = ",".join(scorecard.TARGET_COLUMNS)
    dup = tmp_path / "own.csv"
    dup.write_text(f"{head}\n{shared[0].id},s,w,q,1,N,number,\n", encoding="utf-8")
    with pytest.raises(ValueError, match="already in"):
        scorecard.load_targets(project=dup)
    extra = tmp_path / "extra.csv"
    extra.write_text(f"{head}\nproj.x,s,w,q,1,N,number,\n", encoding="utf-8")
    assert [t.id for t in scorecard.load_targets(project=extra)][-1] == "proj.x"
    with pytest.raises(FileNotFoundError, match="project targets"):
        scorecard.load_targets(project=tmp_path / "none.csv")


def test_load_targets_rejects_bad_files(tmp_path):
    head = ",".join(scorecard.TARGET_COLUMNS)
    dup = tmp_path / "dup.csv"
    dup.write_text(f"{head}\na,s,w,q,1,N,number,\na,s,w,q,2,N,number,\n", encoding="utf-8")
    with pytest.raises(ValueError, match="repeated"):
        scorecard.load_targets(dup)
    cols = tmp_path / "cols.csv"
    cols.write_text("id,published\na,1\n", encoding="utf-8")
    with pytest.raises(ValueError, match="lacks column"):
        scorecard.load_targets(cols)
    kind = tmp_path / "kind.csv"
    kind.write_text(f"{head}\na,s,w,q,1,N,numbr,\n", encoding="utf-8")
    with pytest.raises(ValueError, match="kind"):
        scorecard.load_targets(kind)
    with pytest.raises(KeyError, match="unknown target"):
        compute(["zzz"], targets=[_target("1", id="a")], registry={})


def test_entry_fields():
    names = [f for f in Entry.__dataclass_fields__]
    assert names[:7] == ["id", "published", "reproduced", "unit", "status", "note", "chapter"]


def test_registered_not_yet_needs_a_reason(targets):
    t = next(x for x in targets if x.id == "wright98.pendulum.setup")
    status, value, note = scorecard.judge(t, scorecard.Outcome([1.0, 2.0], "curves not digitised",
                                                             status="not-yet"))
    assert status == "not-yet" and value == [1.0, 2.0] and note == "curves not digitised"
    with pytest.raises(ValueError, match="missing"):
        scorecard.judge(t, scorecard.Outcome([1.0], "", status="not-yet"))
    # A numeric target: not-yet only when the study says so; otherwise the tolerance rule decides.
    n = next(x for x in targets if x.id == "mh09.shoe.slopes")
    assert scorecard.judge(n, scorecard.Outcome(None, "element parameters not published",
                                                status="not-yet"))[0] == "not-yet"


def test_inputs_are_read_but_never_scored():
    """A paper's input (kind ``input``) has one source, read by the studies, but is
    not a result: the scorecard does not list it and refuses a study registered for it."""
    rows = [scorecard.Target("x.input", "paper", "2.1", "a set-up mass", "11.6", "kg", "input", ""),
            scorecard.Target("x.result", "paper", "3", "a peak", "900", "N", "number", "")]
    reg: dict = {}

    @scorecard.reproduces("x.result", chapter="ch", registry=reg)
    def study():
        return {"x.result": scorecard.Outcome(905.0, "computed")}

    entries = scorecard.compute(targets=rows, registry=reg)
    assert [e.id for e in entries] == ["x.result"] and entries[0].status == "reproduced"
    assert scorecard.compute(["x.input", "x.result"], targets=rows, registry=reg)[0].id == "x.result"
    assert scorecard.compute(["x.input"], targets=rows, registry=reg) == []

    @scorecard.reproduces("x.input", chapter="ch", registry=reg)
    def scored_input():
        return {"x.input": 11.6}

    with pytest.raises(ValueError, match="an input is read, not scored"):
        scorecard.compute(targets=rows, registry=reg)
    assert scorecard.parse_published(rows[0]) == 11.6
