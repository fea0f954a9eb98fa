<?xml version="1.0" encoding="UTF-8"?>
<!-- A deadline: two lanes east (lanelets 1 and 2, y in [0, 4] and [4, 8], x in [0, 75]; then 3 and 4 to x = 150), a parked car in lanelet 1 at x = 65, and the goal "in lanelet 3 between t = 3.5 and 4.0 s". The car starts at 12 m/s at x = 35 in lanelet 1: it must pass in lanelet 2 and be back in its own lane within 1 s of passing. Hand-made for Amble after the corpus's DEU_Test-1_1_T-1. -->
<commonRoad commonRoadVersion="2020a" benchmarkID="AMB_Deadline-1_1_T-1" timeStepSize="0.1" date="2026-12-22" author="Amble" affiliation="" source="hand-made">
  <lanelet id="1">
    <leftBound><point><x>0</x><y>4</y></point><point><x>75</x><y>4</y></point></leftBound>
    <rightBound><point><x>0</x><y>0</y></point><point><x>75</x><y>0</y></point></rightBound>
    <successor ref="3"/>
    <adjacentLeft ref="2" drivingDir="same"/>
  </lanelet>
  <lanelet id="2">
    <leftBound><point><x>0</x><y>8</y></point><point><x>75</x><y>8</y></point></leftBound>
    <rightBound><point><x>0</x><y>4</y></point><point><x>75</x><y>4</y></point></rightBound>
    <successor ref="4"/>
    <adjacentRight ref="1" drivingDir="same"/>
  </lanelet>
  <lanelet id="3">
    <leftBound><point><x>75</x><y>4</y></point><point><x>150</x><y>4</y></point></leftBound>
    <rightBound><point><x>75</x><y>0</y></point><point><x>150</x><y>0</y></point></rightBound>
    <predecessor ref="1"/>
    <adjacentLeft ref="4" drivingDir="same"/>
  </lanelet>
  <lanelet id="4">
    <leftBound><point><x>75</x><y>8</y></point><point><x>150</x><y>8</y></point></leftBound>
    <rightBound><point><x>75</x><y>4</y></point><point><x>150</x><y>4</y></point></rightBound>
    <predecessor ref="2"/>
    <adjacentRight ref="3" drivingDir="same"/>
  </lanelet>
  <staticObstacle id="5">
    <type>parkedVehicle</type>
    <shape><rectangle><length>4.5</length><width>2.0</width></rectangle></shape>
    <initialState>
      <position><point><x>65.0</x><y>2.25</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
    </initialState>
  </staticObstacle>
  <planningProblem id="8">
    <initialState>
      <position><point><x>35.1</x><y>2.1</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>12.0</exact></velocity>
      <yawRate><exact>0.0</exact></yawRate>
      <slipAngle><exact>0.0</exact></slipAngle>
    </initialState>
    <goalState>
      <position><lanelet ref="3"/></position>
      <time><intervalStart>35</intervalStart><intervalEnd>40</intervalEnd></time>
    </goalState>
  </planningProblem>
</commonRoad>
