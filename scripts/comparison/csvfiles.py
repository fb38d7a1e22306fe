"""The raw results as CSV files next to the figures; every function returns the path it wrote."""
import csv
import os

from .analysis import dry_cost

SHEAR_CURVE_KEYS = ['axial_strain', 'volumetric_strain', 'u', 'p_eff', 'q', 'sigma_axial', 'sigma_lateral', 'speed',
                    'iter']


def write_all(data, figdir):
    """Every CSV file, in the order the report lists them."""
    return [shear_runs(data, figdir), shear_curves(data, figdir), stability(data, figdir), scaling(data, figdir)]


def _write(figdir, name, header, rows):
    path = os.path.join(figdir, name)
    with open(path, 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    return path


def shear_runs(data, figdir):
    """One line per shear run: its cost, end state, chosen mode and distances to the references."""
    header = ['scene', 'method', 'status', 'message', 'steps', 'wall_s', 'ns_per_ball_step', 'x_dry',
              'final_axial_strain', 'final_u_Pa', 'final_p_eff_Pa', 'final_q_Pa', 'chosen_mode', 'chosen_every',
              'd_u_msflow_ref', 'd_p_msflow_ref', 'd_msflow_ref', 'd_u_flowengine_ref', 'd_p_flowengine_ref',
              'd_flowengine_ref']
    rows = []
    for state, runs in data['shear'].items():
        for r in runs:
            last = r['rows'][-1] if r.get('rows') else {}
            rows.append([state, r['label'], r['status'], r.get('message', ''), r.get('steps'), r.get('wall_s'),
                         r.get('ns_per_ball_step'), r.get('x_dry'), last.get('axial_strain'), last.get('u'),
                         last.get('p_eff'), last.get('q'), r.get('chosen_mode'), r.get('chosen_every')]
                        + [r['dist_' + ref][k] for ref in ('msflow', 'flowengine') for k in ('d_u', 'd_p', 'd')])
    return _write(figdir, 'shear_runs.csv', header, rows)


def shear_curves(data, figdir):
    """Every sample of every shear run."""
    rows = [[state, r['label']] + [row[k] for k in SHEAR_CURVE_KEYS]
            for state, runs in data['shear'].items() for r in runs for row in r.get('rows') or []]
    return _write(figdir, 'shear_curves.csv', ['scene', 'method'] + SHEAR_CURVE_KEYS, rows)


def stability(data, figdir):
    """One line per stability-map cell, msflow's map first."""
    header = ['map', 'method', 'substepping', 'modulus_multiplier', 'dt_multiplier', 'status', 'chosen_mode',
              'chosen_every', 'steps', 'max_abs_u_Pa', 'lateral_error', 'ns_per_ball_step', 'message']
    rows = [[name[4:], c['label'], c.get('substepping', ''), c['modulus'], c['dt'], c['status'], c.get('chosen_mode'),
             c.get('chosen_every'), c.get('steps'), c.get('max_abs_u'), c.get('lateral_error'),
             c.get('ns_per_ball_step'), c.get('message', '')]
            for name in ('map_msflow', 'map_flowengine') for c in data[name]]
    return _write(figdir, 'stability.csv', header, rows)


def scaling(data, figdir):
    """One line per method and box size: cost, cost over dry, and msflow's gather, core and scatter time."""
    header = ['balls', 'method', 'status', 'ns_per_ball_step', 'x_dry', 'chosen_mode', 'chosen_every', 'gather_s',
              'core_s', 'scatter_s', 'wall_s']
    rows = []
    for s in data['scaling']:
        dc = dry_cost(s['runs'])
        for r in s['runs']:
            t = r.get('timers') or {}
            c = r.get('ns_per_ball_step')
            rows.append([s['balls'], r['label'], r.get('status'), c, c / dc if (c and dc) else '', r.get('chosen_mode'),
                         r.get('chosen_every'), t.get('gather'), t.get('core'), t.get('scatter'), r.get('wall_s')])
    return _write(figdir, 'scaling.csv', header, rows)
