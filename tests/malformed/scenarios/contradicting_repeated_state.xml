<?xml version="1.0" encoding="UTF-8"?>
<!-- Malformed-input corpus (tests/malformed/manifest.toml), a copy of tests/commonroad/repeated_initial_state_contradicting.xml: like repeated_initial_state.xml, but the trajectory state at the initial time step puts obstacle 40 at x = 63 instead of the initial state's 60: refused, naming both states (lines) and the values. -->
<commonRoad commonRoadVersion="2020a" benchmarkID="AMB_Repeat-1_2_T-1" timeStepSize="0.1" date="2026-12-17" author="Amble" affiliation="" source="hand-made">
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
  <dynamicObstacle id="40">
    <type>car</type>
    <shape>
      <rectangle><length>4.0</length><width>2.0</width></rectangle>
    </shape>
    <initialState>
      <position><point><x>60.0</x><y>0.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>5.0</exact></velocity>
    </initialState>
    <trajectory>
      <state>
        <position><point><x>63.0</x><y>0.0</y></point></position>
        <orientation><exact>0.0</exact></orientation>
        <time><exact>0</exact></time>
        <velocity><exact>5.0</exact></velocity>
      </state>
      <state>
        <position><point><x>60.5</x><y>0.0</y></point></position>
        <orientation><exact>0.0</exact></orientation>
        <time><exact>1</exact></time>
        <velocity><exact>5.0</exact></velocity>
      </state>
      <state>
        <position><point><x>61.0</x><y>0.0</y></point></position>
        <orientation><exact>0.0</exact></orientation>
        <time><exact>2</exact></time>
        <velocity><exact>5.0</exact></velocity>
      </state>
    </trajectory>
  </dynamicObstacle>
  <planningProblem id="100">
    <initialState>
      <position><point><x>5.0</x><y>0.0</y></point></position>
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
