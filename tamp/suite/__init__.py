"""Benchmark runs over scenario suites (``dlotamp bench``, ``dlotamp report``).

- :mod:`tamp.suite.files`: which problem files a suite holds (a directory, its index);
- :mod:`tamp.suite.rows`: the :class:`Row` of one problem × planner and its vocabulary;
- :mod:`tamp.suite.task`: the picklable :class:`Task` and the worker's :func:`run_task`;
- :mod:`tamp.suite.executors`: the executor registry (``serial``, ``process``, ``dask``);
- :mod:`tamp.suite.runner`: the one problem × planner loop;
- :mod:`tamp.suite.results`: the JSON Lines results file (streaming, resume);
- :mod:`tamp.suite.report`: the report (markdown, HTML, figures) of a results file.

Every file is read and checked (docs/format.md without the geometry) by :func:`load_suites` before
anything runs, so a malformed file stops a run before it starts. A problem whose initial
state is infeasible is a result, not bad input: each planner gets an ``infeasible`` row.
A worker plans through ``tamp.suite.plan`` (looked up at each task), which a test may
substitute.
"""

from tamp.planner import plan
from tamp.suite.executors import EXECUTORS, ExecutorOptions, ExecutorUnavailable
from tamp.suite.files import SUITE_FORMAT, load_suites, suite_files
from tamp.suite.results import RESULTS_FORMAT, ResultsWriter, read_results
from tamp.suite.rows import BENCH_FORMAT, ROW_FIELDS, Row, RowStatus, format_table, results_data
from tamp.suite.runner import in_task_order, make_tasks, pending_tasks, run_suites, run_tasks
from tamp.suite.task import Task, run_task

__all__ = [
    "BENCH_FORMAT",
    "EXECUTORS",
    "RESULTS_FORMAT",
    "ROW_FIELDS",
    "SUITE_FORMAT",
    "ExecutorOptions",
    "ExecutorUnavailable",
    "ResultsWriter",
    "Row",
    "RowStatus",
    "Task",
    "format_table",
    "in_task_order",
    "load_suites",
    "make_tasks",
    "pending_tasks",
    "plan",
    "read_results",
    "results_data",
    "run_suites",
    "run_task",
    "run_tasks",
    "suite_files",
]
