"""cloudsky.dataset: labelled sky datasets rendered with Ray, deterministic and resumable.

The command line is ``cloudsky-dataset`` (:mod:`cloudsky.dataset.cli`); docs/datasets.md
documents the spec, the files and the manifest. Ray and pyarrow are the package's
``dataset`` extra (``pip install 'cloudsky[dataset]'``); they are imported only when a run
needs them.

    >>> from cloudsky import dataset
    >>> spec = dataset.check_spec({"samples": 10, "resolution": [64, 36]})
    >>> dataset.sample_params(spec, 3)["camera"]     # sample 3's parameters: spec and 3 alone
    >>> dataset.run("spec.json", "out/", workers=2)   # 0, or 1 when a sample failed
"""

from __future__ import annotations

from ._render import SampleRenderer, sample_stem
from ._run import DatasetError, finished_record, manifest_row, run
from ._spec import SpecError
from ._spec import check as check_spec
from ._spec import load as load_spec
from ._spec import sample as sample_params

__all__ = [
    "run",
    "check_spec",
    "load_spec",
    "sample_params",
    "sample_stem",
    "SampleRenderer",
    "SpecError",
    "DatasetError",
    "finished_record",
    "manifest_row",
]
