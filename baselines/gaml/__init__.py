"""GAML: the geometry-aware meta-learner for cross-category 6D pose of the thesis' chapter 4.

Modules, in the order of the pipeline (Fig. 4.3): `batch` (the `PoseBatch` of tasks),
`extractor` (RGB-D fusion features per seed point, Sec. 4.4.2), `meta` (the CNP encoder and max
aggregation, Eq. 4.1-4.3), `decoders` (segmentation, Eq. 4.4; keypoint offsets, Eq. 4.5 and the
GNN of Eq. 4.7-4.9), `losses` (focal + L1, Sec. 4.5.3), `voting` (mean shift), `rigid`
(least-squares fitting, Eq. 4.6), `pose` (votes to poses), `network` and `method` (the `GAML` and
`FFB6DLite` methods).
"""
