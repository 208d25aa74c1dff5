"""The agent-based cross-shore beach model.

Pebbles are agents on a 1D cross-shore grid: a transport process sorts them
by size (and optionally shape), an abrasion process pairs neighbours within
each cell and advances every pair through the unified box flow of
:mod:`beachsim.box.unified`; supply and export make an open beach, sand
carries the abraded volume offshore, and forcing drives transport and
abrasion with a wave record. See ``docs/beach_model.md``.

Layout: ``engine/`` (state, process base, driver with hooks, writer,
diagnostics: what every model needs), ``processes/`` (the shipped processes,
each with its parameters and kernels), ``population`` (initial and supplied
pebbles), ``schema`` (the scene schema assembled from the declarations),
``model`` (:class:`Beach`, :func:`resume`), ``memory`` (the memory estimate and
bounds checked before a run), ``trajectories`` (reading snapshots back).

>>> from beachsim.beach import Beach
>>> ds = Beach({"initial": {"count": 5000}, "time": {"t_end": 0.5}}).run("beach.nc")  # doctest: +SKIP
"""
from beachsim.beach.engine.cf import open_output
from beachsim.beach.engine.process import Context, Process, step_order
from beachsim.beach.engine.tables import output_table_markdown, process_table_markdown, variables_table_markdown
from beachsim.beach.engine.write_check import check_writes
from beachsim.beach.engine.state import VARIABLES
from beachsim.beach.engine.variables import Input, Output, Stream, Variable
from beachsim.beach.engine.checkpoint import ResumeError
from beachsim.beach.engine.output_files import OutputPathError
from beachsim.beach.memory import check_resources, estimate_memory
from beachsim.beach.model import Beach, resume
from beachsim.beach.processes import PROCESSES
from beachsim.beach.schema import SCHEMA, build_schema, default_config, schema_markdown, validate_config
from beachsim.config.keys import ConfigError, Key

__all__ = ["Beach", "open_output", "resume", "ResumeError", "OutputPathError", "estimate_memory", "check_resources", "PROCESSES", "Process", "Context", "Variable", "Output", "Stream", "Input", "VARIABLES", "SCHEMA", "ConfigError", "Key",
           "validate_config", "build_schema", "default_config", "schema_markdown", "process_table_markdown",
           "variables_table_markdown", "output_table_markdown", "check_writes", "step_order"]
