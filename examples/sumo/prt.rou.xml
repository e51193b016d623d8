<?xml version="1.0" encoding="UTF-8"?>
<!-- Eight pods on the loop of prt.net.xml, driven by SUMO (Krauss, sigma 0).
     The vType is prt-energy's eco-mobility pod, set up so that SUMO's Energy
     model computes what prt-energy computes without its loss map:
       mass                   = mass_kg                              1332 kg
       rotatingMass           = (rotating_mass_factor - 1) mass_kg   82.584 kg
       frontSurfaceArea       = frontal_area_m2                      2.70 m2
       airDragCoefficient     = 2 drag_coefficient (SUMO's drag has the 1/2,
                                the paper's eq. 3 has not)           0.74
       rollDragCoefficient, radialDragCoefficient, constantPowerIntake = 0
       propulsionEfficiency = recuperationEfficiency = 1,
       recuperationEfficiencyByDecel = 0: the battery sees the mechanical power.
     SUMO's air density is fixed at 1.2041 kg/m3: run.py gives prt-energy the same. -->
<routes>
    <vType id="pod" vClass="passenger" length="3.7" width="1.6" minGap="2.0"
           accel="1.2" decel="1.2" emergencyDecel="3.0" sigma="0" tau="1.0"
           maxSpeed="12" speedFactor="1" mass="1332" emissionClass="Energy/unknown" color="0,0.6,1">
        <param key="has.battery.device" value="true"/>
        <param key="device.battery.capacity" value="50000"/>
        <param key="device.battery.chargeLevel" value="25000"/>
        <param key="loading" value="0"/>
        <param key="rotatingMass" value="82.584"/>
        <param key="frontSurfaceArea" value="2.70"/>
        <param key="airDragCoefficient" value="0.74"/>
        <param key="rollDragCoefficient" value="0"/>
        <param key="radialDragCoefficient" value="0"/>
        <param key="constantPowerIntake" value="0"/>
        <param key="propulsionEfficiency" value="1"/>
        <param key="recuperationEfficiency" value="1"/>
        <param key="recuperationEfficiencyByDecel" value="0"/>
    </vType>
    <!-- through pods: from the south straight once round the loop and on along the straight -->
    <route id="through" edges="main east north_e north_w west main"/>
    <!-- station pods: out of the siding, once round, a 5 s stop back in the siding, then away east -->
    <route id="station" edges="station east north_e north_w west station east"/>
    <vehicle id="p0" type="pod" route="through" depart="0" departPos="10" departSpeed="0"/>
    <vehicle id="p1" type="pod" route="station" depart="4" departPos="60" departSpeed="0">
        <stop lane="station_0" endPos="30" duration="5"/>
    </vehicle>
    <vehicle id="p2" type="pod" route="through" depart="8" departPos="10" departSpeed="0"/>
    <vehicle id="p3" type="pod" route="station" depart="12" departPos="60" departSpeed="0">
        <stop lane="station_0" endPos="30" duration="5"/>
    </vehicle>
    <vehicle id="p4" type="pod" route="through" depart="16" departPos="10" departSpeed="0"/>
    <vehicle id="p5" type="pod" route="station" depart="20" departPos="60" departSpeed="0">
        <stop lane="station_0" endPos="30" duration="5"/>
    </vehicle>
    <vehicle id="p6" type="pod" route="through" depart="24" departPos="10" departSpeed="0"/>
    <vehicle id="p7" type="pod" route="station" depart="28" departPos="60" departSpeed="0">
        <stop lane="station_0" endPos="30" duration="5"/>
    </vehicle>
</routes>
