"""``comparison.md``, section by section, with its figures and CSV files (:func:`write`)."""
import os

from . import csvfiles
from .analysis import analyse
from .fmt import figdir, rel
from .header import header, set_up
from .maps import stability
from .scaling import scaling
from .shear import auto_choice, references, speed_accuracy, stress_paths
from .targets import targets
from .verdict import verdict


def raw_results(data, out):
    """The CSV files, written and listed."""
    paths = csvfiles.write_all(data, figdir(out))
    return '\n'.join(['## Raw results\n', '\n'.join('* `%s`' % rel(p, out) for p in paths) + '\n']), paths


#: The document in order; each section takes the analysed results and the report's directory and returns its
#: text and the files it wrote.
SECTIONS = (header, set_up, stress_paths, speed_accuracy, references, stability, scaling, targets, verdict,
            auto_choice, raw_results)


def write(results, out, msflow_ref, fe_ref):
    """Make the figures and CSVs under ``<out>/figures/comparison`` and write ``<out>/comparison.md``; *results*
    is left unchanged."""
    os.makedirs(figdir(out), exist_ok=True)
    data = analyse(results, msflow_ref, fe_ref)
    texts = [section(data, out)[0] for section in SECTIONS]
    path = os.path.join(out, 'comparison.md')
    with open(path, 'w') as f:
        f.write('\n'.join(texts) + '\n')
    return path
