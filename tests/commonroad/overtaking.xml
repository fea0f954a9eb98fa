<?xml version="1.0" encoding="UTF-8"?>
<!-- Overtaking room: a two-lane road, one lane each way (lanelet 1 east, y in [-1.75, 1.75]; lanelet 2 west beside it on the left, y in [1.75, 5.25], sharing its left bound), a parked van blocking lanelet 1 at x = 60 (4.5 x 2.2 m, centre y = 0.2: 0.35 m left beside it), the goal in lanelet 1 past it. The route's corridor takes in lanelet 2 only from 50 m before the van to 50 m past it (LoadOptions::overtake_lead), and not at all when the bound between them is marked solid. Hand-made for Amble after the corpus's ZAM_Over-1_1. -->
<commonRoad commonRoadVersion="2020a" benchmarkID="AMB_Overtake-1_1_T-1" timeStepSize="0.1" date="2026-12-22" author="Amble" affiliation="" source="hand-made">
  <lanelet id="1">
    <leftBound>
      <point><x>0</x><y>1.75</y></point>
      <point><x>200</x><y>1.75</y></point>
      <lineMarking>dashed</lineMarking>
    </leftBound>
    <rightBound>
      <point><x>0</x><y>-1.75</y></point>
      <point><x>200</x><y>-1.75</y></point>
      <lineMarking>solid</lineMarking>
    </rightBound>
    <adjacentLeft ref="2" drivingDir="opposite"/>
    <laneletType>urban</laneletType>
  </lanelet>
  <lanelet id="2">
    <leftBound>
      <point><x>200</x><y>1.75</y></point>
      <point><x>0</x><y>1.75</y></point>
      <lineMarking>dashed</lineMarking>
    </leftBound>
    <rightBound>
      <point><x>200</x><y>5.25</y></point>
      <point><x>0</x><y>5.25</y></point>
      <lineMarking>solid</lineMarking>
    </rightBound>
    <adjacentLeft ref="1" drivingDir="opposite"/>
    <laneletType>urban</laneletType>
  </lanelet>
  <staticObstacle id="10">
    <type>parkedVehicle</type>
    <shape>
      <rectangle>
        <length>4.5</length>
        <width>2.2</width>
      </rectangle>
    </shape>
    <initialState>
      <position><point><x>60.0</x><y>0.2</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
    </initialState>
  </staticObstacle>
  <planningProblem id="100">
    <initialState>
      <position><point><x>10.0</x><y>0.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>10.0</exact></velocity>
      <acceleration><exact>0.0</exact></acceleration>
      <yawRate><exact>0.0</exact></yawRate>
    </initialState>
    <goalState>
      <position>
        <rectangle>
          <length>20.0</length>
          <width>3.5</width>
          <orientation>0.0</orientation>
          <center><x>130.0</x><y>0.0</y></center>
        </rectangle>
      </position>
      <time><intervalStart>0</intervalStart><intervalEnd>200</intervalEnd></time>
    </goalState>
  </planningProblem>
</commonRoad>
