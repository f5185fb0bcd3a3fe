# Run by Debian's real ParaView (tests/paraview/pvbatch.sh PREFIX check_outputs.py ...), issue 21.
# Opens crackle's outputs the way a user does and checks what ParaView sees against what the
# files and crackle's CSV logs say.
#
#   check_outputs.py run DIR       a run folder: every .pvd, at every time step
#   check_outputs.py specimen DIR  a `crackle specimen` folder: grains.vtu, beams.vtu, plates.vtu
#
# For every dataset (and time step) it asserts
#   - the number of cells and points equals the <Piece> header of the file (plain XML text,
#     so independent of how ParaView decodes the data), and is not zero;
#   - the named arrays are there: grain ids, beam strain and broken flags, the tip's fields;
# and for a run
#   - the time steps of each .pvd equal the .vtu.series index and each frame's TimeValue, and
#     ParaView opens the .vtu.series itself with the same steps and the same last frame;
#   - each frame's time equals the time of its step in force.csv or events.csv where the step is
#     logged there, and lies between the neighbouring force.csv rows otherwise;
#   - the beams marked broken in a frame are as many as the events of events.csv up to its step.
# Prints one line per failure and "paraview check: OK ..." at the end; exits 1 on any failure.
import csv
import json
import os
import re
import sys

from paraview import servermanager
from paraview.simple import OpenDataFile, PVDReader, XMLUnstructuredGridReader

FAILURES = []

# The arrays a user colours and filters by (docs/paraview.md), per set.
ARRAYS = {
    "grains": {"cell": ["id", "damage"]},
    "beams": {"cell": ["id", "eps", "broken", "theta1", "theta2", "failure", "breakable"]},
    "cracks": {"cell": []},
    "plates": {"cell": ["id", "moving"]},
    "tip": {"cell": ["tip_y", "tip_rank", "fpz_top_y"]},
}
SPECIMEN_ARRAYS = {
    "grains": {"cell": ["id", "area", "inertia"]},
    "beams": {"cell": ["id", "grain_i", "grain_j", "eps_th", "theta_th", "breakable"]},
    "plates": {"cell": ["id", "moving"]},
}


def fail(msg):
    FAILURES.append(msg)
    print("FAIL: " + msg)


def piece_counts(path):
    """NumberOfPoints and NumberOfCells from the file's <Piece> element (text before the data)."""
    with open(path, "rb") as f:
        head = f.read(4096).decode("latin-1")
    m = re.search(r'<Piece NumberOfPoints="(\d+)"\s+NumberOfCells="(\d+)"', head)
    if not m:
        fail("%s: no <Piece> header" % path)
        return None
    return int(m.group(1)), int(m.group(2))


def array_names(data, where):
    arrays = data.GetCellData() if where == "cell" else data.GetPointData()
    return {arrays.GetArrayName(k) for k in range(arrays.GetNumberOfArrays())}


def field(data, name):
    a = data.GetFieldData().GetArray(name)
    return None if a is None else a.GetTuple1(0)


def check_grid(label, data, path, wanted):
    expected = piece_counts(path)
    if expected is None:
        return False
    cells, points = data.GetNumberOfCells(), data.GetNumberOfPoints()
    ok = True
    if (points, cells) != expected or cells == 0:
        fail("%s: ParaView reads %d cells, %d points; the file holds %d cells, %d points"
             % (label, cells, points, expected[1], expected[0]))
        ok = False
    for where, names in wanted.items():
        missing = [n for n in names if n not in array_names(data, where)]
        if missing:
            fail("%s: %s arrays %s missing" % (label, where, ", ".join(missing)))
            ok = False
    return ok


def read_csv(path):
    with open(path, newline="") as f:
        return [(int(r["step"]), float(r["t"])) for r in csv.DictReader(f)]


def check_specimen(folder):
    n = 0
    for name, wanted in SPECIMEN_ARRAYS.items():
        path = os.path.join(folder, name + ".vtu")
        if not os.path.exists(path):
            fail("%s missing" % path)
            continue
        reader = XMLUnstructuredGridReader(FileName=[path])
        reader.UpdatePipeline()
        data = servermanager.Fetch(reader)
        n += check_grid(name + ".vtu", data, path, wanted)
    return "%d specimen files" % n


def check_run(folder):
    force = read_csv(os.path.join(folder, "force.csv"))
    events = read_csv(os.path.join(folder, "events.csv"))
    t_of_step = dict(force)
    t_of_step.update(dict(events))
    frames = matched = 0
    for name, wanted in ARRAYS.items():
        pvd = os.path.join(folder, name + ".pvd")
        series_path = os.path.join(folder, name + ".vtu.series")
        if not os.path.exists(pvd):
            if name == "cracks" and not events:
                continue
            fail("%s missing" % pvd)
            continue
        with open(series_path) as f:
            series = json.load(f)["files"]
        reader = PVDReader(FileName=pvd)
        times = list(reader.TimestepValues or [])
        if len(series) == 1 and not times:
            times = [series[0]["time"]]
        if times != [e["time"] for e in series]:
            fail("%s: ParaView's time steps %s... differ from %s" % (pvd, times[:3], series_path))
            continue
        # The JSON index opens too (ParaView's file-series reader), with the same steps and data.
        as_series = OpenDataFile(series_path)
        series_times = list(as_series.TimestepValues or []) if as_series is not None else None
        if len(series) == 1 and not series_times and as_series is not None:
            series_times = [series[0]["time"]]
        if series_times != times:
            fail("%s: ParaView opens it with time steps %s..., the .pvd with %s..."
                 % (series_path, (series_times or [])[:3], times[:3]))
        else:
            as_series.UpdatePipeline(times[-1])
            last = servermanager.Fetch(as_series)
            check_grid(series_path + " at the last step", last, os.path.join(folder, series[-1]["name"]), wanted)
        for entry in series:
            t = entry["time"]
            label = "%s at t = %.17g" % (entry["name"], t)
            reader.UpdatePipeline(t)
            data = servermanager.Fetch(reader)
            frames += 1
            if not check_grid(label, data, os.path.join(folder, entry["name"]), wanted):
                continue
            tv, step = field(data, "TimeValue"), field(data, "step")
            if tv != t or step is None:
                fail("%s: TimeValue %s, step %s" % (label, tv, step))
                continue
            step = int(step)
            if step in t_of_step:
                matched += 1
                if t_of_step[step] != t:
                    fail("%s: step %d has t = %.17g in the CSV logs" % (label, step, t_of_step[step]))
            else:
                before = [(s, tt) for s, tt in force if s < step]
                after = [(s, tt) for s, tt in force if s > step]
                if before and after and not (before[-1][1] < t < after[0][1]):
                    fail("%s: step %d not between force.csv rows %s and %s" % (label, step, before[-1], after[0]))
            if name == "beams":
                broken = data.GetCellData().GetArray("broken")
                n_broken = sum(int(broken.GetTuple1(k)) for k in range(broken.GetNumberOfTuples()))
                n_events = sum(1 for s, _ in events if s <= step)
                if n_broken != n_events:
                    fail("%s: %d beams broken, events.csv has %d breaks up to step %d"
                         % (label, n_broken, n_events, step))
    if matched == 0:
        fail("no frame's step is logged in force.csv or events.csv: the time check compared nothing")
    return "%d frames of %d sets, %d frame times equal to logged steps" % (frames, len(ARRAYS), matched)


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in ("run", "specimen"):
        print("usage: check_outputs.py run|specimen DIR")
        return 2
    what = check_run(sys.argv[2]) if sys.argv[1] == "run" else check_specimen(sys.argv[2])
    if FAILURES:
        print("paraview check: %d failure(s) in %s" % (len(FAILURES), sys.argv[2]))
        return 1
    print("paraview check: OK, %s (%s)" % (what, sys.argv[2]))
    return 0


if __name__ == "__main__":
    # pvbatch ignores the script's exit code unless the interpreter is left by os._exit.
    code = main()
    sys.stdout.flush()
    os._exit(code)
