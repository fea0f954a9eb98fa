<?xml version="1.0" encoding="UTF-8"?>
<!-- Loader class: an initial position off the road network. The only lanelet is y in [-1.75, 1.75]; the start at y = 10 is 8.25 m from it, more than half its width (1.75 m): refused, naming the distance. -->
<commonRoad commonRoadVersion="2020a" benchmarkID="AMB_OffRoad-1_1_T-1" timeStepSize="0.1" date="2026-12-17" author="Amble" affiliation="" source="hand-made">
  <lanelet id="1">
    <leftBound>
      <point><x>0</x><y>1.75</y></point>
      <point><x>100</x><y>1.75</y></point>
    </leftBound>
    <rightBound>
      <point><x>0</x><y>-1.75</y></point>
      <point><x>100</x><y>-1.75</y></point>
    </rightBound>
    <laneletType>urban</laneletType>
  </lanelet>
  <planningProblem id="100">
    <initialState>
      <position><point><x>20.0</x><y>10.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>5.0</exact></velocity>
      <acceleration><exact>0.0</exact></acceleration>
      <yawRate><exact>0.0</exact></yawRate>
    </initialState>
    <goalState>
      <position><lanelet ref="1"/></position>
      <time><intervalStart>0</intervalStart><intervalEnd>150</intervalEnd></time>
    </goalState>
  </planningProblem>
</commonRoad>
