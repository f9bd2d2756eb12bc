"""Floor tags: the tag code, drawing, the detector and the ASCII preview."""
