<?xml version="1.0" encoding="UTF-8"?>
<!-- Loader class: the ego vehicle recorded among the obstacles (criticality-metric files). Obstacle 42 starts at the planning problem's initial time step, 0.3 m from its position and 0.1 rad off its heading: the recorded ego, left out of the world. Obstacle 43 starts 0.6 m away: a real obstacle, kept. -->
<commonRoad commonRoadVersion="2020a" benchmarkID="AMB_Ego-1_1_T-1" timeStepSize="0.1" date="2026-12-17" author="Amble" affiliation="" source="hand-made">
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
  <dynamicObstacle id="42">
    <type>car</type>
    <shape>
      <rectangle><length>4.5</length><width>1.8</width></rectangle>
    </shape>
    <initialState>
      <position><point><x>10.3</x><y>0.0</y></point></position>
      <orientation><exact>0.1</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>8.0</exact></velocity>
    </initialState>
    <trajectory>
      <state>
        <position><point><x>11.1</x><y>0.0</y></point></position>
        <orientation><exact>0.1</exact></orientation>
        <time><exact>1</exact></time>
        <velocity><exact>8.0</exact></velocity>
      </state>
    </trajectory>
  </dynamicObstacle>
  <staticObstacle id="43">
    <type>parkedVehicle</type>
    <shape>
      <circle><radius>0.3</radius></circle>
    </shape>
    <initialState>
      <position><point><x>40.0</x><y>1.2</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
    </initialState>
  </staticObstacle>
  <planningProblem id="100">
    <initialState>
      <position><point><x>10.0</x><y>0.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>8.0</exact></velocity>
      <acceleration><exact>0.0</exact></acceleration>
      <yawRate><exact>0.0</exact></yawRate>
    </initialState>
    <goalState>
      <position><lanelet ref="1"/></position>
      <time><intervalStart>0</intervalStart><intervalEnd>150</intervalEnd></time>
    </goalState>
  </planningProblem>
</commonRoad>
