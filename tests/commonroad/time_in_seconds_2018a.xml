<?xml version="1.0" encoding="UTF-8"?>
<!-- Loader class: the 2018a layout writes time values in seconds (0.1, 0.2, ...), not time steps: the goal window [4, 5] is 4 s to 5 s (read as steps it was 0.4 s to 0.5 s), the obstacle's states are at 0 s, 0.1 s and 0.2 s. -->
<commonRoad commonRoadVersion="2018a" benchmarkID="AMB_Seconds-1_1_T-1" timeStepSize="0.1" date="2026-12-17" author="Amble" affiliation="" source="hand-made">
  <lanelet id="1">
    <leftBound>
      <point><x>0</x><y>1.75</y></point>
      <point><x>100</x><y>1.75</y></point>
    </leftBound>
    <rightBound>
      <point><x>0</x><y>-1.75</y></point>
      <point><x>100</x><y>-1.75</y></point>
    </rightBound>
    <speedLimit>13.89</speedLimit>
  </lanelet>
  <obstacle id="50">
    <role>dynamic</role>
    <type>car</type>
    <shape>
      <rectangle><length>4.0</length><width>2.0</width></rectangle>
    </shape>
    <initialState>
      <position><point><x>60.0</x><y>0.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0.0</exact></time>
      <velocity><exact>5.0</exact></velocity>
    </initialState>
    <trajectory>
      <state>
        <position><point><x>60.5</x><y>0.0</y></point></position>
        <orientation><exact>0.0</exact></orientation>
        <time><exact>0.1</exact></time>
        <velocity><exact>5.0</exact></velocity>
      </state>
      <state>
        <position><point><x>61.0</x><y>0.0</y></point></position>
        <orientation><exact>0.0</exact></orientation>
        <time><exact>0.2</exact></time>
        <velocity><exact>5.0</exact></velocity>
      </state>
    </trajectory>
  </obstacle>
  <planningProblem id="100">
    <initialState>
      <position><point><x>5.0</x><y>0.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0.0</exact></time>
      <velocity><exact>8.0</exact></velocity>
      <acceleration><exact>0.0</exact></acceleration>
      <yawRate><exact>0.0</exact></yawRate>
    </initialState>
    <goalState>
      <position>
        <rectangle>
          <length>10.0</length>
          <width>3.5</width>
          <orientation>0.0</orientation>
          <center><x>45.0</x><y>0.0</y></center>
        </rectangle>
      </position>
      <time><intervalStart>4.0</intervalStart><intervalEnd>5.0</intervalEnd></time>
    </goalState>
  </planningProblem>
</commonRoad>
