<?xml version="1.0"?>
<!-- JSBSim initial conditions at rest, level, at latitude, longitude and altitude 0: where a freshly loaded model's
     initial-condition object is. fwjsb loads it into a model it reuses (fwjsb/plants/jsbsim/loaded_models.py). -->
<initialize name="fwjsb at rest" version="2.0">
  <position frame="ECEF">
    <longitude unit="RAD"> 0 </longitude>
    <latitude unit="RAD" type="geodetic"> 0 </latitude>
    <altitudeMSL unit="FT"> 0 </altitudeMSL>
  </position>
  <orientation unit="RAD" frame="LOCAL"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orientation>
  <velocity unit="FT/SEC" frame="LOCAL"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </velocity>
  <attitude_rate unit="RAD/SEC" frame="BODY"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </attitude_rate>
</initialize>
