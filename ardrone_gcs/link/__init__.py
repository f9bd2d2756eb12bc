"""The only sockets and threads: transports, navdata and video receivers, command sender."""
