"""The few-shot 6D-pose kind (``fewshot-pose``, thesis chapter 5): a test object comes with M posed
RGB-D references and query images of other scenes (`protocol`, `index`), methods predict the
queries' poses (`baselines.sa6d`), scored by ADD-0.1d and its kin per category, with the latency per
query split into segmentation, adaptation, registration and refinement (`evaluate`); training
batches train a base segmentor on the training scenes, cached by its own fingerprint
(`segmentor_cache`). `task` is the kind's `Task`."""
