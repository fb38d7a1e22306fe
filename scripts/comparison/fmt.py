"""How the report writes numbers, tables and links."""
import math
import os

#: Where the figures and CSV files go, under the report's directory.
FIGDIR = os.path.join('figures', 'comparison')


def f(x, fmt='%.3g'):
    """*x* formatted, or 'n/a' if it was not measured (None or not finite)."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return 'n/a'
    return fmt % x


def table(header, rows):
    """A Markdown table."""
    out = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    out += ['| ' + ' | '.join(str(c) for c in row) + ' |' for row in rows]
    return '\n'.join(out)


def rel(path, out):
    """*path* as the report in *out* links it."""
    return os.path.relpath(path, out)


def image(path, out):
    """A Markdown paragraph showing the figure at *path*."""
    return '![](%s)\n' % rel(path, out)


def figdir(out):
    return os.path.join(out, FIGDIR)


def mode_every(run, sep='/'):
    """'mode<sep>every' of the mode msflow chose, or '' if it chose none."""
    return ('%s%s%s' % (run.get('chosen_mode'), sep, run.get('chosen_every'))) if run.get('chosen_mode') else ''
