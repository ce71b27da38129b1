"""Slot models for object discovery (thesis chapter 6): `slot_attention` and `iodine`, the slot
initialisations they share (`inits`: random and the clustering ones), batched k-means and mean-shift
in torch (`clustering`), and their encoder and decoder (`networks`)."""
