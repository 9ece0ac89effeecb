<?xml version="1.0" encoding="UTF-8"?>
<!-- Vehicle types of the lane-change scenario.
     traffic: the other vehicles, IDM car following, SL2015 lane changing, drawn green, desired speeds
              spread by SUMO's usual speed factor distribution (normc(1,0.1,0.2,2)), max speed 16.67 m/s.
     ego:     the controlled vehicle, drawn red; accel/decel cover the commanded range [-9.8, 5.0] m/s^2,
              LC2013 so commanded lane changes are accepted without per-step warnings.
     ego_sublane: the controlled vehicle in sublane mode (lateral resolution set), where SUMO requires a
              sublane model: as ego but SL2015.
     ego_sumo: the ego when SUMO's own driver drives it (rule-based baseline): like the traffic (IDM,
              SL2015, safety checks on) but red and with speed factor 1, accel/decel as the traffic. -->
<additional xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/additional_file.xsd">
    <vType id="traffic" vClass="passenger" carFollowModel="IDM" laneChangeModel="SL2015"
           length="5.0" minGap="2.5" accel="2.6" decel="4.5" emergencyDecel="9.0" sigma="0.5"
           maxSpeed="16.67" speedFactor="normc(1,0.1,0.2,2)" color="green"/>
    <vType id="ego" vClass="passenger" carFollowModel="IDM" laneChangeModel="LC2013"
           length="5.0" minGap="2.5" accel="5.0" decel="9.8" emergencyDecel="9.8" sigma="0"
           maxSpeed="16.67" speedFactor="1" color="red"/>
    <vType id="ego_sublane" vClass="passenger" carFollowModel="IDM" laneChangeModel="SL2015"
           length="5.0" minGap="2.5" accel="5.0" decel="9.8" emergencyDecel="9.8" sigma="0"
           maxSpeed="16.67" speedFactor="1" color="red"/>
    <vType id="ego_sumo" vClass="passenger" carFollowModel="IDM" laneChangeModel="SL2015"
           length="5.0" minGap="2.5" accel="2.6" decel="4.5" emergencyDecel="9.0" sigma="0"
           maxSpeed="16.67" speedFactor="1" color="red"/>
</additional>
