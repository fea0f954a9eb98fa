<?xml version="1.0" encoding="UTF-8"?>
<!-- Loader class: room for a lane change. The route is 1 -> 2 (goal lanelet 2); lanelet 5 runs beside 1 in the same direction (x in [0, 50], y in [1.75, 5.25]) and lanelet 6 beside it on the right in the opposite direction. The corridor covers 5 where it is adjacent (width 7 m for x < 50), not 6, and only the route's lane past x = 50 (3.5 m). -->
<commonRoad commonRoadVersion="2020a" benchmarkID="AMB_Adjacent-1_1_T-1" timeStepSize="0.1" date="2026-12-17" author="Amble" affiliation="" source="hand-made">
  <lanelet id="1">
    <leftBound>
      <point><x>0</x><y>1.75</y></point>
      <point><x>50</x><y>1.75</y></point>
    </leftBound>
    <rightBound>
      <point><x>0</x><y>-1.75</y></point>
      <point><x>50</x><y>-1.75</y></point>
    </rightBound>
    <successor ref="2"/>
    <adjacentLeft ref="5" drivingDir="same"/>
    <adjacentRight ref="6" drivingDir="opposite"/>
    <laneletType>urban</laneletType>
  </lanelet>
  <lanelet id="2">
    <leftBound>
      <point><x>50</x><y>1.75</y></point>
      <point><x>100</x><y>1.75</y></point>
    </leftBound>
    <rightBound>
      <point><x>50</x><y>-1.75</y></point>
      <point><x>100</x><y>-1.75</y></point>
    </rightBound>
    <predecessor ref="1"/>
    <laneletType>urban</laneletType>
  </lanelet>
  <lanelet id="5">
    <leftBound>
      <point><x>0</x><y>5.25</y></point>
      <point><x>50</x><y>5.25</y></point>
    </leftBound>
    <rightBound>
      <point><x>0</x><y>1.75</y></point>
      <point><x>50</x><y>1.75</y></point>
    </rightBound>
    <adjacentRight ref="1" drivingDir="same"/>
    <laneletType>urban</laneletType>
  </lanelet>
  <lanelet id="6">
    <leftBound>
      <point><x>50</x><y>-5.25</y></point>
      <point><x>0</x><y>-5.25</y></point>
    </leftBound>
    <rightBound>
      <point><x>50</x><y>-1.75</y></point>
      <point><x>0</x><y>-1.75</y></point>
    </rightBound>
    <adjacentRight ref="1" drivingDir="opposite"/>
    <laneletType>urban</laneletType>
  </lanelet>
  <planningProblem id="100">
    <initialState>
      <position><point><x>5.0</x><y>0.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>10.0</exact></velocity>
      <acceleration><exact>0.0</exact></acceleration>
      <yawRate><exact>0.0</exact></yawRate>
    </initialState>
    <goalState>
      <position><lanelet ref="2"/></position>
      <time><intervalStart>0</intervalStart><intervalEnd>150</intervalEnd></time>
    </goalState>
  </planningProblem>
</commonRoad>
