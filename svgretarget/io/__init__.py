"""SVG at the edges: reading drawings into dense polylines, writing frames and animations."""
