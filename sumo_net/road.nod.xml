<?xml version="1.0" encoding="UTF-8"?>
<!-- Nodes of the lane-change road: its start (x = 0) and its end (x = 1000 m). -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="start" x="0.0" y="0.0" type="priority"/>
    <node id="end" x="1000.0" y="0.0" type="priority"/>
</nodes>
