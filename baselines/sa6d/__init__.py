"""SA6D (thesis chapter 5): few-shot 6D pose of novel objects in clutter from M posed RGB-D references.

- `segmentor`: the UCN-like base segmentor (RGB-D -> unit per-pixel embeddings, UCN's metric loss);
- `meanshift`: instances by von Mises-Fisher mean-shift of the embeddings;
- `adaptation`: online self-adaptation of a copy of the segmentor (Eq. 5.1) and the query's segment;
- `clouds`: back-projection, the object model from the positive segments, its diameter;
- `registration`: Open3D global registration (FPFH, RANSAC, fast global registration) and ICP;
- `selector`: crops, the Gen6D-like selector and whole-image detector;
- `method`: the methods (`SA6D` with its ablations, `Gen6DLike`) and `batches`: what they take.
"""
