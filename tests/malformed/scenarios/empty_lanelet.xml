<?xml version="1.0" encoding="UTF-8"?>
<!-- Malformed-input corpus (tests/malformed/manifest.toml): a lanelet whose bounds have no points. -->
<commonRoad commonRoadVersion="2020a" benchmarkID="AMB_Curve-1_1_T-1" timeStepSize="0.1" date="2024-01-01" author="Amble" affiliation="" source="hand-made">
  <location>
    <geoNameId>-999</geoNameId>
    <gpsLatitude>999.0</gpsLatitude>
    <gpsLongitude>999.0</gpsLongitude>
  </location>
  <scenarioTags><urban/></scenarioTags>
  <lanelet id="1">
    <leftBound>
      <point><x>0</x><y>1.75</y></point>
      <point><x>20.0</x><y>1.75</y></point>
      <point><x>40</x><y>1.75</y></point>
      <lineMarking>dashed</lineMarking>
    </leftBound>
    <rightBound>
      <point><x>0</x><y>-1.75</y></point>
      <point><x>20.0</x><y>-1.75</y></point>
      <point><x>40</x><y>-1.75</y></point>
    </rightBound>
    <successor ref="2"/>
    <laneletType>urban</laneletType>
    <trafficSignRef ref="10"/>
  </lanelet>
  <lanelet id="2">
    <leftBound>
    </leftBound>
    <rightBound>
    </rightBound>
    <predecessor ref="1"/>
    <laneletType>urban</laneletType>
    <trafficSignRef ref="10"/>
  </lanelet>
  <trafficSign id="10">
    <trafficSignElement>
      <trafficSignID>274</trafficSignID>
      <additionalValue>8.33</additionalValue>
    </trafficSignElement>
    <position><point><x>1.0</x><y>-2.5</y></point></position>
    <virtual>false</virtual>
  </trafficSign>
  <staticObstacle id="20">
    <type>parkedVehicle</type>
    <shape>
      <circle><radius>0.5</radius></circle>
    </shape>
    <initialState>
      <position><point><x>25.0</x><y>-1.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
    </initialState>
  </staticObstacle>
  <dynamicObstacle id="21">
    <type>bicycle</type>
    <shape>
      <polygon>
        <point><x>-0.9</x><y>-0.3</y></point>
        <point><x>0.9</x><y>-0.3</y></point>
        <point><x>0.9</x><y>0.3</y></point>
        <point><x>-0.9</x><y>0.3</y></point>
      </polygon>
    </shape>
    <initialState>
      <position><point><x>10.0</x><y>1.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>4.0</exact></velocity>
    </initialState>
    <trajectory>
      <state>
        <position><point><x>10.4</x><y>1.0</y></point></position>
        <orientation><exact>0.0</exact></orientation>
        <time><exact>1</exact></time>
        <velocity><exact>4.0</exact></velocity>
      </state>
      <state>
        <position><point><x>10.8</x><y>1.0</y></point></position>
        <orientation><exact>0.0</exact></orientation>
        <time><exact>2</exact></time>
        <velocity><exact>4.0</exact></velocity>
      </state>
    </trajectory>
  </dynamicObstacle>
  <planningProblem id="100">
    <initialState>
      <position><point><x>3.0</x><y>0.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>5.0</exact></velocity>
      <acceleration><exact>0.0</exact></acceleration>
      <yawRate><exact>0.0</exact></yawRate>
    </initialState>
    <goalState>
      <position><lanelet ref="2"/></position>
      <time><intervalStart>50</intervalStart><intervalEnd>90</intervalEnd></time>
    </goalState>
  </planningProblem>
</commonRoad>
