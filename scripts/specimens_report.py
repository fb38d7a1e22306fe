"""doc/specimens.md's measured tables, from the JSON files of ``scripts/make_specimens.py --json``.

    /usr/bin/python3 scripts/specimens_report.py results/specimens-cylinder.json results/specimens-box.json \
        [--doc doc/specimens.md]

Replaces what lies between the document's markers (:data:`BEGIN`, :data:`END`) with the provenance of the runs,
a table per state and cell (mean and range over the seeds) and a table of every seed's attempts. The rest of the
document is written by hand.
"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEGIN, END = '<!-- make_specimens: begin -->', '<!-- make_specimens: end -->'
TOLERANCE = 0.02  # the tolerance on e0_cell, msflow.specimen.E_TOLERANCE


def _spread(values, digits=3):
    v = np.asarray(values, dtype=float)
    return '%.*f (%.*f..%.*f)' % (digits, v.mean(), digits, v.min(), digits, v.max())


def _attempts(s):
    """One seed's attempts: compaction friction [rate if not the first's] -> the targeted void ratio, kept in bold."""
    tg = s['targeting']
    if not tg:
        return 'no targeting'
    rate0 = tg['attempts'][0]['compaction_rate']
    parts = []
    for a in tg['attempts']:
        text = '%.4g%s -> %.3f' % (a['value'], '' if a['compaction_rate'] == rate0 else ' [%.3g /s]' % a['compaction_rate'],
                                   a.get('e0', a['e0_cell']))
        parts.append('**%s**' % text if a['attempt'] == tg['chosen'] else text)
    reason = '' if tg['within_tolerance'] else '; ' + tg['stop_reason']
    return ', '.join(parts) + reason


def render(runs):
    """The generated block from the loaded JSON files *runs*."""
    lines = [BEGIN, '']
    for r in runs:
        lines.append(r['header'].strip())
        if r.get('source'):  # make_specimens.py --saved: the specimens of an earlier run, reported again
            lines.append('(reported from the specimens that this run prepared and saved, with its times: %s)'
                         % r['source'].strip().strip('*'))
        lines.append('')
    specs = [s for r in runs for s in r['specimens']]
    lines += ['| state | cell | balls | e0_cell mean (min..max) | e0_inner mean (min..max) | seeds within +-%.2f of '
              'the target | time per specimen, mean (all attempts) [s] |' % TOLERANCE, '|---|---|---|---|---|---|---|']
    groups = []
    for s in specs:
        if (s['state'], s['cell']) not in groups:
            groups.append((s['state'], s['cell']))
    for state, cell in groups:
        g = [s for s in specs if (s['state'], s['cell']) == (state, cell)]
        within = [s['seed'] for s in g if abs(s['e0_cell'] - s['e_target']) <= TOLERANCE]
        lines.append('| %s (target %.2f) | %s | %d | %s | %s | %s | %.0f |'
                     % (state, g[0]['e_target'], cell, g[0]['n_balls'], _spread([s['e0_cell'] for s in g]),
                        _spread([s['e0_inner'] for s in g]),
                        'all' if len(within) == len(g) else ', '.join('seed %d' % k for k in within) or 'none',
                        np.mean([s['time_s'] for s in g])))
    lines += ['', 'Per seed: e0_cell (e0_inner); the attempts as compaction friction [compaction rate, if not the '
              "first attempt's] -> e0_cell, the kept one in bold, and why the search stopped when it missed the "
              'tolerance; then the time of all attempts.', '']
    seeds = sorted({s['seed'] for s in specs})
    lines += ['| state, cell | %s |' % ' | '.join('seed %d' % k for k in seeds), '|---|%s' % ('---|' * len(seeds))]
    for state, cell in groups:
        by_seed = {s['seed']: s for s in specs if (s['state'], s['cell']) == (state, cell)}
        cells = []
        for k in seeds:
            s = by_seed.get(k)
            cells.append('' if s is None else '%.3f (%.3f): %s; %.0f s' % (s['e0_cell'], s['e0_inner'], _attempts(s),
                                                                            s['time_s']))
        lines.append('| %s %s | %s |' % (state, cell, ' | '.join(cells)))
    lines += ['', END]
    return '\n'.join(lines)


def splice(doc_text, block):
    """*doc_text* with its generated block replaced by *block*; ValueError if the markers are missing."""
    if BEGIN not in doc_text or END not in doc_text:
        raise ValueError('specimens_report: the document has no %s ... %s block' % (BEGIN, END))
    head, rest = doc_text.split(BEGIN, 1)
    return head + block + rest.split(END, 1)[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('runs', nargs='+', help='JSON files of make_specimens.py --json')
    ap.add_argument('--doc', default=os.path.join(ROOT, 'doc', 'specimens.md'))
    args = ap.parse_args(argv)
    runs = []
    for path in args.runs:
        with open(path) as f:
            runs.append(json.load(f))
    with open(args.doc) as f:
        text = f.read()
    with open(args.doc, 'w') as f:
        f.write(splice(text, render(runs)))
    print('specimens_report: wrote the measured tables of %s' % args.doc)


if __name__ == '__main__':
    sys.exit(main())
