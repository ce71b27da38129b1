"""The category builders, one module per category, registered by name in `NAMES`.

To add a category, write ``categories/<name>.py`` (see ``mug.py``) and add ``"<name>"`` to
`NAMES`. Nothing here imports a builder: the library imports
``assets.procedural.categories.<name>`` on first use.

A category module defines:

    SIZE_RANGE: tuple[float, float]   real-world size in metres, measured along SIZE_AXIS
    SIZE_AXIS: str                    "x" (length), "y" (width), "z" (height) or "max"
    SYMMETRY: Symmetry | Callable[[list[Part]], Symmetry]
    def build(rng: numpy.random.Generator) -> list[Part]
"""

NAMES: tuple[str, ...] = (
    "airplane",
    "bag",
    "basket",
    "bathtub",
    "bed",
    "bench",
    "bicycle",
    "birdhouse",
    "bookshelf",
    "bottle",
    "bus",
    "cabinet",
    "camera",
    "cap",
    "car",
    "chair",
    "display",
    "earphone",
    "helmet",
    "lamp",
    "laptop",
    "loudspeaker",
    "motorcycle",
    "mug",
    "piano",
    "pillow",
    "printer",
    "remote",
    "rifle",
    "sofa",
    "table",
    "telephone",
    "train",
    "vessel",
    "washer",
)

if len(set(NAMES)) != len(NAMES):
    raise RuntimeError(f"duplicate category names in {NAMES}")
