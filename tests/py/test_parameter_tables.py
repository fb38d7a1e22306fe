"""A parameter is written in the C++ Parameters struct (with its default), named in the binding's table, and
declared once in Python: the core's table, from which the engine's attributes that the core shares take their
default, unit and documentation. These tests hold the three together: a core made from Python and one made from
the engine must not differ."""
from msflow import _core
from msflow.core import CORE_PARAMETERS
from msflow.paper import PAPER_FLUID_MODULUS, PAPER_PERMEABILITY


def test_the_python_core_table_has_the_cpp_defaults():
    cpp = dict(_core.defaultParameters())
    assert set(cpp) == set(CORE_PARAMETERS)
    assert {name: CORE_PARAMETERS[name][0] for name in cpp} == cpp


def test_the_engine_attributes_shared_with_the_core_have_its_defaults():
    from msflow.engine_attributes import ATTRIBUTES  # no YADE needed: the table is plain data
    shared = set(ATTRIBUTES) & set(CORE_PARAMETERS)
    assert {"fluidModulus", "permeability", "sphereFactor", "sphereRadius", "forceModel", "pressureLaw"} <= shared
    # None is the engine's own choice (wallImages: by NewtonIntegrator's damping), made when it builds the core.
    chosen = {n for n in shared if ATTRIBUTES[n][0] is None}
    assert chosen <= {"wallImages"}
    assert {n: ATTRIBUTES[n][0] for n in shared - chosen} == {n: CORE_PARAMETERS[n][0] for n in shared - chosen}


def test_the_defaults_are_the_papers_values():
    assert CORE_PARAMETERS["fluidModulus"][0] == PAPER_FLUID_MODULUS == 2.0 * 10**6.5
    assert CORE_PARAMETERS["permeability"][0] == PAPER_PERMEABILITY == 1e-3


def test_the_engine_hands_its_core_every_shared_attribute_but_the_two_it_chooses():
    from msflow.engine_attributes import ATTRIBUTES, CORE_SHARED
    assert set(CORE_SHARED) == (set(ATTRIBUTES) & set(CORE_PARAMETERS)) - {"wallImages", "darcy"}


def test_the_engine_documents_a_shared_attribute_as_the_core_does():
    from msflow.engine_attributes import ATTRIBUTES, CORE_SHARED
    for name in CORE_SHARED:
        default, unit, _, doc = ATTRIBUTES[name]
        assert (default, unit, doc) == CORE_PARAMETERS[name], name
