"""The Ray side of ``exo.campaign(..., backend="ray")`` (loaded by ``ray_backend.rs``).

The wheel's Rust code opens the journal and knows which runs are left; this module only sends
chunks of them to Ray tasks, each of which calls ``exo.campaign_cases`` (the Rust run, the GIL
released) on its worker, and hands every finished chunk back as it comes. A task whose worker
dies is retried by Ray; a chunk whose retries are spent comes back with its error instead of
rows, and the Rust side journals an ``error`` row for each of its runs.
"""

import sys

import ray

_started = False


def start(address):
    """Joins the Ray instance at ``address`` (None: the one this process already has, else a new
    local one); returns its CPU count."""
    global _started
    if not ray.is_initialized():
        ray.init(address=address)
        _started = True
    # The task below is sent by value: a worker imports exo itself, not this module.
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    return max(1, int(ray.cluster_resources().get("CPU", 1)))


def _cases(config_text, seed, indices, root):
    import exo

    return exo.campaign_cases(config_text, seed, indices, root=root)


def run(chunks, config_text, seed, root, retries):
    """Yields (chunk, rows, None) for each chunk as it finishes (rows: its runs' journal lines),
    or (chunk, None, error) when its task failed after ``retries`` retries."""
    task = ray.remote(max_retries=retries)(_cases)
    pending = {task.remote(config_text, seed, chunk, root): chunk for chunk in chunks}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        chunk = pending.pop(ready[0])
        try:
            rows = ray.get(ready[0])
        except Exception as e:  # noqa: BLE001 - any failure of the task becomes its runs' error rows
            yield chunk, None, f"{type(e).__name__}: {e}"
        else:
            yield chunk, rows, None


def stop():
    """Shuts down the Ray instance ``start`` made (one it joined is left running)."""
    global _started
    if _started:
        ray.shutdown()
        _started = False
