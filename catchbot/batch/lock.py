"""One run at a time in an output folder: a lock file, OUT/.catchbot.lock, held with
``fcntl.flock`` for as long as the run writes there.

flock is advisory and belongs to the open file: the kernel releases it when the holder's
process ends, however it ends (SIGKILL, a crash, a power cut of a network client aside), so a
killed run never leaves a lock that blocks the folder. The file itself stays (removing it would
let two runs hold locks on two different files); while held, it names its holder: pid, host,
command and start time, which a refused run quotes.

A process may take the lock on a folder it already holds (a study's command locks OUT, and
each of its batches its own folder): the lock is counted, and released with the last."""

import datetime
import fcntl
import json
import os
import socket
import sys
from pathlib import Path

from catchbot.batch.store import BatchError

LOCK_FILE = ".catchbot.lock"

#: The folders this process holds: resolved path -> [file descriptor, how many holds].
_HELD: dict[str, list[int]] = {}


def _holder(fd: int) -> str:
    """The description a lock file holds ("pid 12 on host, `catchbot grid`, since ..."), or
    what can be said without one."""
    try:
        info = json.loads(os.pread(fd, 4096, 0).decode("utf-8", "replace"))
        return f"pid {info['pid']} on {info['host']}, `{info['command']}`, since {info['started']}"
    except (OSError, ValueError, KeyError, TypeError):
        return "a process that has not yet said which"


class FolderLock:
    """A context manager holding out_dir's lock; BatchError, naming the folder and the run
    holding it, when another process holds it. `command` is what the holder says it runs (the
    command line by default)."""

    def __init__(self, out_dir: Path, command: str | None = None):
        self.out_dir = Path(out_dir)
        self.command = command if command is not None else " ".join(sys.argv)
        self._key = str(self.out_dir.resolve())

    def acquire(self) -> None:
        held = _HELD.get(self._key)
        if held is not None:
            held[1] += 1
            return
        path = self.out_dir / LOCK_FILE
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as e:
            raise BatchError(
                f"cannot lock the output folder {self.out_dir} ({path}: {e.strerror or e})"
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # BlockingIOError: another process holds it
            holder = _holder(fd)
            os.close(fd)
            raise BatchError(
                f"the output folder {self.out_dir} is in use by another catchbot run ({holder}); "
                "wait for it to end, or give another --out"
            ) from None
        command = self.command if len(self.command) <= 200 else self.command[:197] + "..."
        info = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "command": command,
            "started": datetime.datetime.now(datetime.timezone.utc).strftime(
                "%Y-%m-%d %H:%M:%S UTC"
            ),
        }
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, (json.dumps(info) + "\n").encode(), 0)
        except OSError:  # a full disk: the lock holds all the same, unnamed
            pass
        _HELD[self._key] = [fd, 1]

    def release(self) -> None:
        held = _HELD.get(self._key)
        if held is None:
            return
        held[1] -= 1
        if held[1] > 0:
            return
        del _HELD[self._key]
        fd = held[0]
        try:
            os.ftruncate(fd, 0)  # no stale description once free
        except OSError:
            pass
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)

    def __enter__(self) -> "FolderLock":
        self.acquire()
        return self

    def __exit__(self, *exc) -> None:
        self.release()
