<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-15T00:09:06.013590+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="prt.nod.xml"/>
        <edge-files value="prt.edg.xml"/>
    </input>

    <output>
        <output-file value="prt.net.xml"/>
        <output.original-names value="false"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
        <junctions.corner-detail value="0"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,-6.00,200.00,80.00" origBoundary="0.00,-6.00,200.00,80.00" projParameter="!"/>

    <edge id=":n1_0" function="internal">
        <lane id=":n1_0_0" index="0" speed="8.00" length="0.10" width="2.00" shape="200.00,40.00 200.00,40.00"/>
    </edge>
    <edge id=":n2_0" function="internal">
        <lane id=":n2_0_0" index="0" speed="8.00" length="0.10" width="2.00" shape="100.00,80.00,3.00 100.00,80.00,3.00"/>
    </edge>
    <edge id=":n3_0" function="internal">
        <lane id=":n3_0_0" index="0" speed="8.00" length="0.10" width="2.00" shape="0.00,40.00 0.00,40.00"/>
    </edge>
    <edge id=":nd_0" function="internal">
        <lane id=":nd_0_0" index="0" speed="6.50" length="14.87" width="2.00" shape="38.48,0.00 42.20,-0.18 45.86,-0.69 49.49,-1.46 53.10,-2.44"/>
    </edge>
    <edge id=":nd_1" function="internal">
        <lane id=":nd_1_0" index="0" speed="9.00" length="14.73" width="2.00" shape="38.48,0.00 53.21,0.00"/>
    </edge>
    <edge id=":nm_0" function="internal">
        <lane id=":nm_0_0" index="0" speed="6.50" length="14.87" width="2.00" shape="146.90,-2.44 150.51,-1.46 154.14,-0.69 157.80,-0.18 161.52,0.00"/>
    </edge>
    <edge id=":nm_1" function="internal">
        <lane id=":nm_1_0" index="0" speed="9.00" length="14.73" width="2.00" shape="146.79,0.00 161.52,0.00"/>
    </edge>

    <edge id="east" from="nm" to="n1" priority="-1" spreadType="center" shape="160.00,0.00 175.00,0.00 177.45,0.12 179.88,0.48 182.26,1.08 184.57,1.90 186.78,2.95 188.89,4.21 190.86,5.67 192.68,7.32 194.33,9.14 195.79,11.11 197.05,13.22 198.10,15.43 198.92,17.74 199.52,20.12 199.88,22.55 200.00,25.00 200.00,40.00">
        <lane id="east_0" index="0" speed="8.00" length="67.73" width="2.00" shape="161.52,0.00 175.00,0.00 177.45,0.12 179.88,0.48 182.26,1.08 184.57,1.90 186.78,2.95 188.89,4.21 190.86,5.67 192.68,7.32 194.33,9.14 195.79,11.11 197.05,13.22 198.10,15.43 198.92,17.74 199.52,20.12 199.88,22.55 200.00,25.00 200.00,40.00"/>
    </edge>
    <edge id="main" from="nd" to="nm" priority="-1" spreadType="center">
        <lane id="main_0" index="0" speed="10.00" length="93.58" width="2.00" shape="53.21,0.00 146.79,0.00"/>
    </edge>
    <edge id="north_e" from="n1" to="n2" priority="-1" spreadType="center" shape="200.00,40.00 200.00,55.00 199.88,57.45 199.52,59.88 198.92,62.26 198.10,64.57 197.05,66.78 195.79,68.89 194.33,70.86 192.68,72.68 190.86,74.33 188.89,75.79 186.78,77.05 184.57,78.10 182.26,78.92 179.88,79.52 177.45,79.88 175.00,80.00 170.00,80.00,0.04 165.00,80.00,0.15 160.00,80.00,0.31 155.00,80.00,0.53 150.00,80.00,0.78 145.00,80.00,1.06 140.00,80.00,1.35 135.00,80.00,1.65 130.00,80.00,1.94 125.00,80.00,2.22 120.00,80.00,2.47 115.00,80.00,2.69 110.00,80.00,2.85 105.00,80.00,2.96 100.00,80.00,3.00">
        <lane id="north_e_0" index="0" speed="8.00" length="129.33" width="2.00" shape="200.00,40.00 200.00,55.00 199.88,57.45 199.52,59.88 198.92,62.26 198.10,64.57 197.05,66.78 195.79,68.89 194.33,70.86 192.68,72.68 190.86,74.33 188.89,75.79 186.78,77.05 184.57,78.10 182.26,78.92 179.88,79.52 177.45,79.88 175.00,80.00 170.00,80.00,0.04 165.00,80.00,0.15 160.00,80.00,0.31 155.00,80.00,0.53 150.00,80.00,0.78 145.00,80.00,1.06 140.00,80.00,1.35 135.00,80.00,1.65 130.00,80.00,1.94 125.00,80.00,2.22 120.00,80.00,2.47 115.00,80.00,2.69 110.00,80.00,2.85 105.00,80.00,2.96 100.00,80.00,3.00"/>
    </edge>
    <edge id="north_w" from="n2" to="n3" priority="-1" spreadType="center" shape="100.00,80.00,3.00 95.00,80.00,2.96 90.00,80.00,2.85 85.00,80.00,2.69 80.00,80.00,2.47 75.00,80.00,2.22 70.00,80.00,1.94 65.00,80.00,1.65 60.00,80.00,1.35 55.00,80.00,1.06 50.00,80.00,0.78 45.00,80.00,0.53 40.00,80.00,0.31 35.00,80.00,0.15 30.00,80.00,0.04 25.00,80.00 22.55,79.88 20.12,79.52 17.74,78.92 15.43,78.10 13.22,77.05 11.11,75.79 9.14,74.33 7.32,72.68 5.67,70.86 4.21,68.89 2.95,66.78 1.90,64.57 1.08,62.26 0.48,59.88 0.12,57.45 0.00,55.00 0.00,40.00">
        <lane id="north_w_0" index="0" speed="8.00" length="129.33" width="2.00" shape="100.00,80.00,3.00 95.00,80.00,2.96 90.00,80.00,2.85 85.00,80.00,2.69 80.00,80.00,2.47 75.00,80.00,2.22 70.00,80.00,1.94 65.00,80.00,1.65 60.00,80.00,1.35 55.00,80.00,1.06 50.00,80.00,0.78 45.00,80.00,0.53 40.00,80.00,0.31 35.00,80.00,0.15 30.00,80.00,0.04 25.00,80.00 22.55,79.88 20.12,79.52 17.74,78.92 15.43,78.10 13.22,77.05 11.11,75.79 9.14,74.33 7.32,72.68 5.67,70.86 4.21,68.89 2.95,66.78 1.90,64.57 1.08,62.26 0.48,59.88 0.12,57.45 0.00,55.00 0.00,40.00"/>
    </edge>
    <edge id="station" from="nd" to="nm" priority="-1" spreadType="center" shape="40.00,0.00 42.50,-0.12 45.00,-0.44 47.50,-0.94 50.00,-1.56 52.50,-2.26 55.00,-3.00 57.50,-3.74 60.00,-4.44 62.50,-5.06 65.00,-5.56 67.50,-5.88 70.00,-6.00 90.00,-6.00 100.00,-6.00 110.00,-6.00 120.00,-6.00 130.00,-6.00 132.50,-5.88 135.00,-5.56 137.50,-5.06 140.00,-4.44 142.50,-3.74 145.00,-3.00 147.50,-2.26 150.00,-1.56 152.50,-0.94 155.00,-0.44 157.50,-0.12 160.00,0.00">
        <lane id="station_0" index="0" speed="5.00" length="94.67" width="2.00" shape="53.10,-2.44 55.00,-3.00 57.50,-3.74 60.00,-4.44 62.50,-5.06 65.00,-5.56 67.50,-5.88 70.00,-6.00 90.00,-6.00 100.00,-6.00 110.00,-6.00 120.00,-6.00 130.00,-6.00 132.50,-5.88 135.00,-5.56 137.50,-5.06 140.00,-4.44 142.50,-3.74 145.00,-3.00 146.90,-2.44"/>
    </edge>
    <edge id="west" from="n3" to="nd" priority="-1" spreadType="center" shape="0.00,40.00 0.00,25.00 0.12,22.55 0.48,20.12 1.08,17.74 1.90,15.43 2.95,13.22 4.21,11.11 5.67,9.14 7.32,7.32 9.14,5.67 11.11,4.21 13.22,2.95 15.43,1.90 17.74,1.08 20.12,0.48 22.55,0.12 25.00,0.00 40.00,0.00">
        <lane id="west_0" index="0" speed="8.00" length="67.73" width="2.00" shape="0.00,40.00 0.00,25.00 0.12,22.55 0.48,20.12 1.08,17.74 1.90,15.43 2.95,13.22 4.21,11.11 5.67,9.14 7.32,7.32 9.14,5.67 11.11,4.21 13.22,2.95 15.43,1.90 17.74,1.08 20.12,0.48 22.55,0.12 25.00,0.00 38.48,0.00"/>
    </edge>

    <junction id="n1" type="priority" x="200.00" y="40.00" incLanes="east_0" intLanes=":n1_0_0" shape="199.00,40.00 201.00,40.00 199.00,40.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="n2" type="priority" x="100.00" y="80.00" z="3.00" incLanes="north_e_0" intLanes=":n2_0_0" shape="100.00,81.00,3.00 100.00,79.00,3.00 100.00,81.00,3.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="n3" type="priority" x="0.00" y="40.00" incLanes="north_w_0" intLanes=":n3_0_0" shape="-1.00,40.00 1.00,40.00 -1.00,40.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="nd" type="priority" x="40.00" y="0.00" incLanes="west_0" intLanes=":nd_0_0 :nd_1_0" shape="53.21,1.00 53.21,-1.00 53.15,-1.41 53.04,-3.46 38.48,-1.00 38.48,1.00">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="nm" type="priority" x="160.00" y="0.00" incLanes="station_0 main_0" intLanes=":nm_0_0 :nm_1_0" shape="161.52,1.00 161.52,-1.00 146.96,-3.46 146.85,-1.41 146.79,-1.00 146.79,1.00">
        <request index="0" response="10" foes="10" cont="0"/>
        <request index="1" response="00" foes="01" cont="0"/>
    </junction>

    <connection from="east" to="north_e" fromLane="0" toLane="0" via=":n1_0_0" dir="s" state="M"/>
    <connection from="main" to="east" fromLane="0" toLane="0" via=":nm_1_0" dir="s" state="M"/>
    <connection from="north_e" to="north_w" fromLane="0" toLane="0" via=":n2_0_0" dir="s" state="M"/>
    <connection from="north_w" to="west" fromLane="0" toLane="0" via=":n3_0_0" dir="s" state="M"/>
    <connection from="station" to="east" fromLane="0" toLane="0" via=":nm_0_0" dir="s" state="m"/>
    <connection from="west" to="station" fromLane="0" toLane="0" via=":nd_0_0" dir="s" state="M"/>
    <connection from="west" to="main" fromLane="0" toLane="0" via=":nd_1_0" dir="s" state="M"/>

    <connection from=":n1_0" to="north_e" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n2_0" to="north_w" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n3_0" to="west" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":nd_0" to="station" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":nd_1" to="main" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":nm_0" to="east" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":nm_1" to="east" fromLane="0" toLane="0" dir="s" state="M"/>

</net>
