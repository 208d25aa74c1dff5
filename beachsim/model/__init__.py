"""The agent-based cross-shore beach model (issue 4).

Pebbles are agents on a 1D cross-shore grid: a transport process sorts them
by size (and optionally shape), an abrasion process pairs neighbours within
each cell and advances every pair through the unified box flow of
:mod:`beachsim.unified`; supply and export make an open beach. See
``docs/beach_model.md``.

>>> from beachsim.model import Beach
>>> ds = Beach({"initial": {"count": 5000}, "time": {"t_end": 0.5}}).run("beach.nc")  # doctest: +SKIP
"""
from beachsim.model.beach import PROCESSES, Beach
from beachsim.model.process import Process, process_table_markdown, variables_table_markdown
from beachsim.model.schema import SCHEMA, ConfigError, default_config, schema_markdown, validate_config
from beachsim.model.state import VARIABLES, Variable

__all__ = ["Beach", "PROCESSES", "Process", "Variable", "VARIABLES", "SCHEMA", "ConfigError", "validate_config",
           "default_config", "schema_markdown", "process_table_markdown", "variables_table_markdown"]
