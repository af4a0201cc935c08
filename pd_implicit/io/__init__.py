"""Files and pictures: result files (``results``: RESULT.npz writer and reader, SUMMARY.json, the terminal
summary), the ParaView export (``mesh``), and contour pictures (``figures``)."""
