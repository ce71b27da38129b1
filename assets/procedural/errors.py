"""The exception for a wrong request to the asset library."""


class AssetError(ValueError):
    """An unknown category, a negative instance or seed, or a category builder that broke the
    contract. The message is one line, fit to show to a user."""
