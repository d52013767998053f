"""Each cell record names the machine its seconds were measured on, and the report says which
machines a suite's cells ran on: timings from two machines are not comparable."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from hdbench.machine import describe, machine_info
from hdbench.report.render import machines_line, render_report
from hdbench.results import flatten_records, load_cell_records
from tests.fixtures.fakes import run_fake_suite_once


def test_machine_info_reads_the_cpu_and_its_vector_extensions(tmp_path):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text(
        "processor\t: 0\nmodel name\t: AMD EPYC\nflags\t\t: fpu sse2 avx2 fma\n\n"
        "processor\t: 1\nmodel name\t: AMD EPYC\nflags\t\t: fpu sse2 avx2 fma\n"
    )
    info = machine_info(cpuinfo)
    assert info["cpu"] == "AMD EPYC" and info["simd"] == "avx2"
    assert info["native_bf16"] is False and info["cores"] >= 1 and info["threads"] >= 1
    cpuinfo.write_text("model name\t: AMD EPYC\nflags\t\t: avx2 avx512f avx512_bf16\n")
    info = machine_info(cpuinfo)
    assert info["simd"] == "avx2+avx512f+avx512_bf16" and info["native_bf16"] is True
    # Both name themselves `AMD EPYC`; the one-line descriptions still differ.
    line = describe({**info, "cores": 2, "threads": 1, "torch": "2.13.0+cpu", "gpu": None})
    assert line == "AMD EPYC, 2 cores, avx2+avx512f+avx512_bf16, torch 2.13.0+cpu, 1 thread"
    unknown = machine_info(tmp_path / "missing")
    assert unknown["simd"] == "" and unknown["native_bf16"] is None


@pytest.mark.slow
def test_every_cell_records_its_machine_and_the_report_names_the_machines(tmp_path):
    suite, results = run_fake_suite_once(tmp_path)
    records = load_cell_records(results)
    assert records and all(r["machine"]["cores"] >= 1 for r in records)
    here = describe(records[0]["machine"])
    assert set(flatten_records(records)["machine"]) == {here}
    text = render_report(suite, results_dir=results, out_dir=tmp_path / "report").read_text()
    assert f"`{here}` ({len(records)} cells)" in text
    assert "Training cost (the machines above)" in text

    # A cell from before records named machines reads as not recorded, and one re-evaluated
    # on another machine keeps where it was trained.
    old, moved = records[0], records[1]
    del old["machine"]
    moved["train_machine"] = {**moved["machine"], "cpu": "Other CPU"}
    for rec in (old, moved):
        (results / "cells" / f"{rec['key']}.json").write_text(json.dumps(rec))
    line = machines_line(flatten_records(load_cell_records(results)))
    assert f"`{here}` ({len(records) - 1} cells)" in line and "not recorded (1 cell)" in line
    assert "of their training, re-evaluated elsewhere" in line and "Other CPU" in line


def test_results_from_before_machines_were_recorded_render_as_before():
    records = pd.DataFrame([{"status": "finished", "label": "HD"}])
    assert machines_line(records) == ""
