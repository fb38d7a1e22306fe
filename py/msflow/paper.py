"""The reference paper's values (doc/method.md cites where each is from), named once for the library, the
scripts and the tests."""

#: Ew [Pa], the fluid modulus of Table 1: 2.0 x 10^6.5 (the engine's default).
PAPER_FLUID_MODULUS = 2.0 * 10**6.5
#: Ew [Pa] as the paper's text gives it: 2.3 x 10^6.5 (Table 1 and the text disagree; the default is Table 1's).
PAPER_TEXT_FLUID_MODULUS = 2.3 * 10**6.5
#: kn [N/m], the balls' normal contact stiffness of Table 1: 5.0 x 10^6.5.
PAPER_NORMAL_STIFFNESS = 5.0 * 10**6.5
#: k [m/s], the hydraulic conductivity of Table 1.
PAPER_PERMEABILITY = 1e-3
