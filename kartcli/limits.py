"""The limits on what one run may read or ask for, each defined once.

They keep a mistyped range or a wrong file from exhausting memory or time,
and are documented in docs/output.md.
"""

#: Points of one value range, or of one sweep grid per config (``--max-points`` raises it).
MAX_POINTS = 50_000_000
#: Bytes of one input file; a kart file is a few hundred.
MAX_FILE_BYTES = 1_000_000
#: Rows a table may hold; bigger results belong in CSV or Parquet.
MAX_TABLE_ROWS = 10_000
#: Rows of one ``check`` (configs × models × operating points, every requirement):
#: each is held as a row object, about 1 kB; a gate needs far fewer, a sweep streams.
MAX_CHECK_ROWS = 1_000_000
#: Bytes of one data-logger export (``kartcli log``, ``replay``): an hour at 100 Hz of
#: 30 channels is about 100 MB; the log is held in memory while it is read.
MAX_LOG_BYTES = 200_000_000
