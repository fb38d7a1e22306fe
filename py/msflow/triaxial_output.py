"""What a triaxial run writes: history.csv, summary.json, the final contact network and the progress line.

Units are SI, stresses in Pa, compression positive (soil mechanics), strains as fractions."""
import csv
import json
import math
import os
import time

import numpy as np

#: Columns of history.csv, in order. The first eight are the ones every run writes; the others
#: let a reader check Terzaghi's principle and the servo.
COLUMNS = ('axial_strain', 'deviator_stress', 'mean_total_stress', 'mean_effective_stress', 'pore_pressure',
           'volumetric_strain', 'max_contact_force', 'coordination_number',
           'axial_total_stress', 'lateral_total_stress', 'top_stress', 'bottom_stress',
           'axial_effective_stress', 'lateral_effective_stress', 'boundary_mean_stress', 'terzaghi_residual', 'time', 'steps', 'wall_time')


class History(object):
    """Rows of history.csv, kept in memory and appended to the file as they come (a crashed or
    interrupted run leaves what it measured)."""

    def __init__(self, path):
        self.path, self.rows = path, []
        with open(path, 'w', newline='') as f:
            csv.writer(f).writerow(COLUMNS)

    def add(self, row):
        bad = [k for k in COLUMNS if not math.isfinite(row[k])]
        if bad:
            raise FloatingPointError('triaxial: non-finite %s at axial strain %.4g' % (', '.join(bad),
                                                                                     row['axial_strain']))
        self.rows.append(row)
        with open(self.path, 'a', newline='') as f:
            csv.writer(f).writerow(['%.9g' % row[k] for k in COLUMNS])

    def column(self, name):
        return np.array([r[name] for r in self.rows])


def read_history(path):
    """history.csv as a dict of numpy arrays keyed by column name."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0].keys()} if rows else {}


def value_at(history, strain, name):
    """Column *name* linearly interpolated at axial strain *strain* (NaN outside the range)."""
    x = history['axial_strain']
    if len(x) == 0 or strain < x[0] or strain > x[-1]:
        return float('nan')
    return float(np.interp(strain, x, history[name]))


def write_summary(path, summary):
    with open(path, 'w') as f:
        json.dump(summary, f, indent=2, sort_keys=True)


def write_contacts(path, segments):
    """The normal contact force network: one row per contact, end points [m] and normal force [N]."""
    with open(path, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(('x1', 'y1', 'z1', 'x2', 'y2', 'z2', 'normal_force', 'with_wall'))
        for s in segments:
            w.writerow(['%.6g' % v for v in s[:7]] + [int(s[7])])


def read_contacts(path):
    return np.loadtxt(path, delimiter=',', skiprows=1, ndmin=2)


def make_dirs(out):
    os.makedirs(out, exist_ok=True)
    os.makedirs(os.path.join(out, 'vtk'), exist_ok=True)


class Progress(object):
    """One terminal line every *interval* of axial strain: strain, u, p', q, steps and the time left."""

    def __init__(self, goal, interval, label):
        self.goal, self.interval, self.label = goal, interval, label
        self.start, self.next = time.time(), interval

    def update(self, row, force=False):
        ea = row['axial_strain']
        if ea < self.next and not force:
            return
        while self.next <= ea:
            self.next += self.interval
        elapsed = time.time() - self.start
        left = elapsed * max(self.goal - ea, 0.0) / ea if ea > 0 else float('nan')
        print('%s  axial strain %5.2f %%  u %8.2f kPa  p\' %7.2f kPa  q %7.2f kPa  steps %8d  elapsed %5.0f s'
              '  left ~%4.0f s' % (self.label, 100 * ea, row['pore_pressure'] / 1e3,
                                   row['mean_effective_stress'] / 1e3, row['deviator_stress'] / 1e3,
                                   row['steps'], elapsed, left), flush=True)
