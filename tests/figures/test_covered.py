"""src/figures/common.py: covered() finds a legend or an inset over plotted data (the check every
figure passes before it is saved, issue 17), and legend_outside() puts the legend where it
covers nothing. Run: python3 test_covered.py SRC_FIGURES_DIR"""
import os
import sys

os.environ.setdefault("MPLBACKEND", "Agg")
sys.path.insert(0, sys.argv[1])
from common import covered, legend_outside, plt  # noqa: E402

failures = []


def expect(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL: " + what)


# Points filling the lower left corner, where loc="lower left" puts the legend.
xs = [0.05 * k for k in range(1, 12)]
fig, ax = plt.subplots()
ax.plot(xs, [0.0] * len(xs), "o", label="a curve along the bottom")
ax.plot([0.3], [0.05], "s", label="one more point")
ax.set_ylim(-0.1, 1.0)
ax.set_xlim(0, 1)
ax.legend(loc="lower left")
expect([w for w, _ in covered(fig)] == ["legend"], "a legend over points is found")
plt.close(fig)

fig, ax = plt.subplots()
ax.plot(xs, [0.0] * len(xs), "o", label="a curve along the bottom")
ax.set_ylim(-0.1, 1.0)
legend_outside(ax)
expect(covered(fig) == [], "a legend below the axes covers nothing")
plt.close(fig)

fig, ax = plt.subplots()
ax.plot([0.8, 0.9], [0.8, 0.9], "o")
ax.plot([0.1], [0.1], "o")
ax.set_xlim(0, 1)
ax.set_ylim(0, 1)
ins = ax.inset_axes([0.6, 0.6, 0.38, 0.38])
ins.plot([1, 2], [1, 2])
expect([w for w, _ in covered(fig)] == ["inset"], "an inset over points is found")
plt.close(fig)

fig, ax = plt.subplots()
ax.plot([0.1, 0.2], [0.1, 0.2], "o")
ax.set_xlim(0, 1)
ax.set_ylim(0, 1)
ins = ax.inset_axes([0.6, 0.6, 0.38, 0.38])
ins.plot([1, 2], [1, 2])
expect(covered(fig) == [], "an inset over empty space covers nothing")
plt.close(fig)

print("test_covered: %s" % ("%d failure(s)" % len(failures) if failures else "OK"))
sys.exit(1 if failures else 0)
