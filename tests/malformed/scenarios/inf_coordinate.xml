<?xml version="1.0" encoding="UTF-8"?>
<!-- Malformed-input corpus (tests/malformed/manifest.toml): an infinite coordinate in a lanelet bound. -->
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
      <point><x>20.0</x><y>inf</y></point>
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
      <point><x>40.0000</x><y>1.7500</y></point>
      <point><x>44.4193</x><y>2.0978</y></point>
      <point><x>48.7297</x><y>3.1327</y></point>
      <point><x>52.8252</x><y>4.8291</y></point>
      <point><x>56.6049</x><y>7.1453</y></point>
      <point><x>59.9758</x><y>10.0242</y></point>
    </leftBound>
    <rightBound>
      <point><x>40.0000</x><y>-1.7500</y></point>
      <point><x>44.9668</x><y>-1.3591</y></point>
      <point><x>49.8113</x><y>-0.1960</y></point>
      <point><x>54.4142</x><y>1.7105</y></point>
      <point><x>58.6622</x><y>4.3137</y></point>
      <point><x>62.4506</x><y>7.5494</y></point>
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
