<?xml version="1.0" encoding="UTF-8"?>
<!-- The PRT loop's junctions: x, y, z in m. n2 is the top of the hill. -->
<nodes>
    <node id="nd" x="40" y="0" z="0" type="priority"/>
    <node id="nm" x="160" y="0" z="0" type="priority"/>
    <node id="n1" x="200" y="40" z="0" type="priority"/>
    <node id="n2" x="100" y="80" z="3" type="priority"/>
    <node id="n3" x="0" y="40" z="0" type="priority"/>
</nodes>
