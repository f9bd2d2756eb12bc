"""The drone's network facts (spec 1): its address, its four ports; defined here once."""

from __future__ import annotations

#: the AR.Drone's own address on its Wi-Fi network (spec 1)
DRONE_ADDRESS = "192.168.1.1"
#: UDP: navdata from the drone (spec 3)
NAVDATA_PORT = 5554
#: UDP (TCP on later firmwares): the video stream (spec 5)
VIDEO_PORT = 5555
#: UDP: AT commands to the drone (spec 4)
AT_PORT = 5556
#: TCP: the configuration dump (spec 4.9)
CONTROL_PORT = 5559
