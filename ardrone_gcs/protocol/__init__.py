"""Sans-I/O codecs: AT commands, navdata, UVLC video (no sockets, threads or clocks)."""
