"""Many throws: the thesis's 30-throw grid (chapter 6) or any list, run in parallel on any
``concurrent.futures.Executor`` (a local process pool by default; dask.distributed's
``Client.get_executor()`` or another cluster's executor runs the same code unchanged).

An output folder holds one batch:

- ``results.csv``: one row per throw, appended (flushed and synced) as each finishes, so an
  interrupted run loses no finished throw;
- ``scenario.yaml`` and ``throws.yaml``: the scenario and the throws the rows were made with.

Every throw is checked (``Throw.validate``) before anything runs: one that cannot be caught
on the catch plane is not simulated but recorded at once as a row with the verdict
``invalid_throw`` and the reason in its ``note``; the batch goes on. A throw whose simulation
raises is recorded with verdict ``error`` and its error; the others go on.

``resume=True`` keeps the rows already in results.csv and runs only the rest. It refuses
(:class:`BatchError`) when the scenario differs from the folder's scenario.yaml, or when a throw
has the test number of a recorded throw (in throws.yaml or in a row) but another initial state
or target: rows made with other settings are never mixed in. A resume may add throws (new test
numbers): the folder's record grows. Damaged rows (torn by a kill, a wrong number of fields, a
test number that is not a number or not one of the batch's, a repeated test) are dropped and
their throws run again; so are the ``error`` rows. The file is then rewritten atomically with
every intact row kept byte for byte. A run without resume refuses a folder that already holds a
batch unless told to overwrite it (``overwrite``; the library's default, the command line's
``--overwrite``), and then starts it over.

One run at a time: a run holds the folder's lock (``OUT/.catchbot.lock``, catchbot.batch.lock)
while it writes there; another is refused (BatchError) with the holder's pid, host, command and
start time. The kernel releases the lock when its process ends, however it ends.

A batch that stops part-way (a full disk, a worker process killed) raises BatchFailed, one line
that says why; every row written before is kept, and a resume runs the rest."""

from catchbot.batch.lock import LOCK_FILE, FolderLock
from catchbot.batch.runner import (
    Progress,
    default_executor,
    invalid_row,
    run_batch,
    run_one,
)
from catchbot.batch.store import (
    RESULTS_FILE,
    SCENARIO_FILE,
    THROWS_FILE,
    BatchError,
    BatchFailed,
    ResultsWriter,
    check_fresh,
    prepare_out_dir,
    read_results,
    result_columns,
    write_atomically,
)
from catchbot.batch.throws import (
    GRID_H,
    GRID_X,
    MAX_THROWS,
    THROW_COLUMNS,
    BatchThrow,
    grid_throws,
    region_grid,
    throws_from_file,
)
from catchbot.batch.verdicts import CAUGHT, ERROR, INVALID, is_caught

__all__ = [
    "CAUGHT",
    "ERROR",
    "GRID_H",
    "GRID_X",
    "INVALID",
    "LOCK_FILE",
    "MAX_THROWS",
    "RESULTS_FILE",
    "SCENARIO_FILE",
    "THROWS_FILE",
    "THROW_COLUMNS",
    "BatchError",
    "BatchFailed",
    "FolderLock",
    "BatchThrow",
    "Progress",
    "ResultsWriter",
    "check_fresh",
    "default_executor",
    "grid_throws",
    "invalid_row",
    "is_caught",
    "prepare_out_dir",
    "read_results",
    "region_grid",
    "result_columns",
    "run_batch",
    "run_one",
    "write_atomically",
    "throws_from_file",
]
