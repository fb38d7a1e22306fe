"""scripts/dense_gap.py: the runs it asks for and the section it writes, on made-up run folders."""
import csv
import json
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..', '..', 'scripts'))
import dense_gap  # noqa: E402
import validation_report  # noqa: E402

COLUMNS = ('axial_strain', 'mean_effective_stress', 'deviator_stress', 'pore_pressure', 'volumetric_strain',
           'max_contact_force', 'lateral_total_stress', 'top_stress', 'bottom_stress')


def fake_run(folder, p_final, f_final):
    """A run whose p' and Fmax grow linearly in the axial strain up to *p_final*, *f_final* at 20 %."""
    os.makedirs(folder)
    with open(os.path.join(folder, 'summary.json'), 'w') as f:
        json.dump({'e0_cell': 0.83, 'e0_inner': 0.71}, f)
    strain = np.linspace(0.0, 0.2, 21)
    with open(os.path.join(folder, 'history.csv'), 'w', newline='') as f:
        out = csv.writer(f)
        out.writerow(COLUMNS)
        for e in strain:
            s = e / 0.2
            out.writerow([e, 20e3 + s * (p_final - 20e3), s * p_final, -s * (p_final - 20e3), -0.01 * s, s * f_final,
                          20e3, 30e3, 25e3])


def test_every_variant_runs_on_every_seed_and_reuses_the_default_specimens():
    jobs = dense_gap.jobs([1, 2], 0.2, '/main')
    assert len(jobs) == 2 * len(dense_gap.VARIANTS)
    by_name = {j[0]: j for j in jobs}
    assert by_name['cavitation_seed2'][3] == '/main/dense_seed2/specimen.yade.gz'
    assert by_name['e0_inner_seed1'][3] is None and '--e0-inner' in by_name['e0_inner_seed1'][2]


def test_the_section_counts_the_seeds_in_both_bands_and_reads_the_default_runs_earlier(tmp_path):
    main, gap, figs = tmp_path / 'main', tmp_path / 'gap', tmp_path / 'figs'
    os.makedirs(figs)
    for k, (p, f) in enumerate([(400e3, 400.0), (420e3, 380.0)], start=1):
        fake_run(str(main / ('dense_seed%d' % k)), p, f)
    fake_run(str(gap / 'cavitation_seed1'), 150e3, 100.0)  # in both bands
    fake_run(str(gap / 'cavitation_seed2'), 150e3, 300.0)  # force out of its band
    lines = []
    dense_gap.section(validation_report.load, validation_report.run_info, str(gap), str(main), [1, 2], 0.2, str(figs),
                      'figs', lines.append)
    text = '\n'.join(lines)
    row = next(x for x in lines if x.startswith('| cavitation'))
    assert row.endswith('| 1 of 2 |') and '150.0 (150.0..150.0)' in row
    default = next(x for x in lines if x.startswith('| default'))
    assert '410.0 (400.0..420.0)' in default and default.endswith('| 0 of 2 |')
    earlier = next(x for x in lines if 'read at 10 %' in x)
    assert '215.0 (210.0..220.0)' in earlier  # p' at 10 %: halfway up the made-up line
    assert 'e0_inner' not in ''.join(x for x in lines if x.startswith('| specimen prepared'))  # not run: no row
    assert os.path.exists(figs / 'dense_gap_stress_path.png') and 'dense_gap_stress_path.png' in text


def test_no_runs_no_section(tmp_path):
    lines = []
    dense_gap.section(validation_report.load, validation_report.run_info, str(tmp_path / 'gap'), str(tmp_path),
                      [1], 0.2, str(tmp_path), '.', lines.append)
    assert lines == []


def test_localisation_tells_a_band_from_a_uniform_shear():
    shares = dense_gap.reference_shares()
    assert shares['uniform'] == pytest.approx(0.2, abs=0.01)  # every ball strained alike: the top fifth's share
    assert shares['uniform'] < shares['noisy'] < 0.35 and shares['band'] > 0.6
