"""What a long-running server process does once it has started up."""

from __future__ import annotations

import gc


def freeze_startup_objects() -> None:
    """Put everything made so far (modules, the app, a source's recording) out of the cyclic
    garbage collector's sight: it lives as long as the process anyway. Otherwise every full
    collection walks those few hundred thousand objects, 50-100 ms during which the server
    answers nobody; afterwards it walks only what the process makes while it runs."""
    gc.collect()
    gc.freeze()
