<?xml version="1.0" encoding="UTF-8"?>
<!-- The lane-change road: one straight edge, 2 lanes, 1000 m, speed limit 16.67 m/s (60 km/h). -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="road" from="start" to="end" numLanes="2" speed="16.67" priority="1"/>
</edges>
