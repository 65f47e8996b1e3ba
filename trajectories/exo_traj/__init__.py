"""exo_traj: the nominal sit-to-stand motions of exo (Mungai & Grizzle 2021, Sections II-V).

Direct collocation over the hybrid models of Section II-C with CasADi and IPOPT, the
virtual-constraint design of Section IV-D and the MCAP files the Rust side loads.
"""

PIPELINE_VERSION = "0.4.0"
