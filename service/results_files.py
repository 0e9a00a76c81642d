"""Writing a run's results to files: summary.json, timeseries.csv, access.csv."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from service.spec import ScenarioSpec
from service.time_grid import sample_times_iso
from workers.pipeline import AnalysisResult

__all__ = ["write_outputs"]


def write_outputs(out: Path, spec: ScenarioSpec, result: AnalysisResult) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(result.summary, indent=2) + "\n")
    times = sample_times_iso(spec.epoch, spec.step_s, 0, int(spec.samples), 1)
    with open(out / "timeseries.csv", "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["time", *result.series])
        writer.writerows(zip(times, *(c.tolist() for c in result.series.values()), strict=True))
    with open(out / "access.csv", "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["satellite", "start", "end", "duration_s", "max_elevation_deg"])
        for w in result.windows:
            writer.writerow(
                [
                    w["satellite"],
                    times[w["start_index"]],
                    times[w["end_index"]],
                    w["duration_s"],
                    round(w["max_elevation_deg"], 4),
                ]
            )
