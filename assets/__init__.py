"""Object assets: the procedural library and user mesh folders."""
