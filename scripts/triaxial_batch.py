"""One line of a yade-batch parameter table: an undrained triaxial test (see :mod:`msflow.triaxial`).

    yade-batch scripts/triaxial_batch.table            # every line, spread over the cores (-j N to choose)
    yade-batch --job-threads 1 -j 2 --log 'results/batch/@.log' scripts/triaxial_batch.table

Run it from the repository's top directory (the table names the script by that path); yade-batch writes one
log per job next to the script unless told otherwise (``--log 'results/batch/@.log'``). MSFLOW_BATCH_OUT changes the output directory (default results/batch).

Columns (any can be omitted; defaults as in the table's header): state ('loose' or 'dense'), seed, mode,
fluid_modulus [Pa], permeability [m/s], strain, cell, lateral_friction, description (names the output
directory results/batch/<description>). Run without a table, it does one loose test with the defaults.
"""
import os
import sys

from yade import O, utils

from msflow import triaxial
from msflow.paper import PAPER_FLUID_MODULUS, PAPER_PERMEABILITY

utils.readParamsFromTable(state='loose', seed=1, mode='coupled', fluid_modulus=PAPER_FLUID_MODULUS, permeability=PAPER_PERMEABILITY,
                          strain=0.2, cell='cylinder', lateral_friction=0.0, noTableOk=True)
from yade.params import table  # noqa: E402  (filled by readParamsFromTable)

# yade-batch puts the description column in O.tags, not in the table
name = O.tags['description'] if 'description' in O.tags.keys() else '%s_seed%d' % (table.state, table.seed)
out = os.path.join(os.environ.get('MSFLOW_BATCH_OUT', 'results/batch'), name)
argv = ['--seed', str(table.seed), '--mode', table.mode, '--fluid-modulus', repr(table.fluid_modulus),
        '--permeability', repr(table.permeability), '--strain', repr(table.strain), '--cell', table.cell,
        '--lateral-friction', repr(table.lateral_friction), '--out', out]
triaxial.main(table.state, argv)
sys.exit(0)
