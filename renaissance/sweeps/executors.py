"""Where a sweep's units run: in this process (``InlineExecutor``, and ``needs_this_process`` says
when a config or env leaves no other choice), a local pool's spawned workers (``worker_init``), or
a Dask cluster (``dask_executor``). Any ``concurrent.futures.Executor`` works; these are the ones
``renaissance.sweeps.sweep`` makes itself.
"""
from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from concurrent.futures import Executor, Future

import torch

from renaissance.rl.taskconfig import TaskConfig


class InlineExecutor(Executor):
    """An ``Executor`` that runs each call at once, in this process: a sweep with no worker
    processes to start (what smoke-scale sweeps use, whose jobs take less time than a worker's
    imports), or for configs and envs defined where no worker can import them."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as e:  # noqa: BLE001  (handed to the caller, as a pool would)
            future.set_exception(e)
        return future


def needs_this_process(task: TaskConfig) -> str | None:
    """Why ``task`` cannot run in spawned worker processes (None when it can): a config class or
    an env defined in ``__main__`` (a notebook, a script run directly) does not exist in a fresh
    interpreter, where pickle looks it up by module and name."""
    if type(task).__module__ == "__main__":
        return f"its config class {type(task).__name__} is defined in __main__"
    import gymnasium as gym

    import renaissance.envs  # noqa: F401  (what a worker registers before it makes the env)

    try:
        entry = gym.spec(task.env_id).entry_point
    except gym.error.Error:
        return None  # a "module:id" env, or an unknown one: the worker imports or fails on its own
    module = entry.split(":")[0] if isinstance(entry, str) else getattr(entry, "__module__", "")
    if module == "__main__":
        return f"its env {task.env_id} is registered from __main__"
    return None


def registration_of(env_id: str) -> dict | None:
    """What a spawned worker needs to make ``env_id`` as the driver does: its registry entry, to
    register there too (an id registered in the user's own module, which a worker never imports).
    None for the project's envs (a worker imports them), a ``module:id`` spelling (gymnasium
    imports the module), or an id not registered."""
    import gymnasium as gym

    import renaissance.envs  # noqa: F401

    if ":" in env_id or env_id not in gym.registry or env_id.startswith("renaissance/"):
        return None
    spec = gym.registry[env_id]
    return {"id": spec.id, "entry_point": spec.entry_point, "kwargs": dict(spec.kwargs),
            "max_episode_steps": spec.max_episode_steps, "reward_threshold": spec.reward_threshold,
            "nondeterministic": spec.nondeterministic, "order_enforce": spec.order_enforce,
            "disable_env_checker": spec.disable_env_checker}


def worker_init(registrations: tuple[dict, ...] = ()) -> None:
    """A pool worker trains on one core (the pool provides the parallelism), and knows the envs
    the driver registered (``registration_of``)."""
    torch.set_num_threads(1)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if registrations:
        import gymnasium as gym

        for r in registrations:
            if r["id"] not in gym.registry:
                gym.register(**r)


@contextlib.contextmanager
def dask_executor(address: str, n_workers: int = 2, connect_timeout: float = 30.0) -> Iterator[tuple[Executor, int]]:
    """``(executor, threads)`` of a Dask cluster: ``address`` of a running scheduler
    (``tcp://host:8786``, given up on after ``connect_timeout`` seconds), or ``"local"`` for a
    ``LocalCluster`` of ``n_workers`` single-threaded worker processes on this machine. Closes
    what it opened on exit."""
    from distributed import Client, LocalCluster

    with contextlib.ExitStack() as stack:
        if address == "local":
            cluster = stack.enter_context(LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                                       dashboard_address=None))
            client = stack.enter_context(Client(cluster))
        else:
            try:
                client = stack.enter_context(Client(address, timeout=connect_timeout))
            except OSError as e:
                raise ValueError(f"cannot reach a Dask scheduler at {address}: {e}") from e
        threads = sum(client.nthreads().values())
        if threads == 0:
            raise ValueError(f"the Dask scheduler at {address} has no workers")
        yield client.get_executor(), threads
