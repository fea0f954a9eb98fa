<?xml version="1.0" encoding="UTF-8"?>
<!-- Hand-made fixture in the CommonRoad 2018a layout: two parallel
     same-direction lanes and a successor, speed limits inside lanelets,
     obstacles as <obstacle><role>, a rectangular goal. -->
<commonRoad commonRoadVersion="2018a" benchmarkID="AMB_TwoLanes-1_1_T-1" timeStepSize="0.1" date="2024-01-01" author="Amble" affiliation="" source="hand-made">
  <lanelet id="100">
    <leftBound>
      <point><x>0</x><y>1.75</y></point>
      <point><x>25.0</x><y>1.75</y></point>
      <point><x>50</x><y>1.75</y></point>
      <lineMarking>dashed</lineMarking>
    </leftBound>
    <rightBound>
      <point><x>0</x><y>-1.75</y></point>
      <point><x>25.0</x><y>-1.75</y></point>
      <point><x>50</x><y>-1.75</y></point>
    </rightBound>
    <successor ref="101"/>
    <adjacentLeft ref="200" drivingDir="same"/>
    <speedLimit>13.89</speedLimit>
  </lanelet>
  <lanelet id="101">
    <leftBound>
      <point><x>50</x><y>1.75</y></point>
      <point><x>75.0</x><y>1.75</y></point>
      <point><x>100</x><y>1.75</y></point>
      <lineMarking>dashed</lineMarking>
    </leftBound>
    <rightBound>
      <point><x>50</x><y>-1.75</y></point>
      <point><x>75.0</x><y>-1.75</y></point>
      <point><x>100</x><y>-1.75</y></point>
    </rightBound>
    <predecessor ref="100"/>
    <speedLimit>8.33</speedLimit>
  </lanelet>
  <lanelet id="200">
    <leftBound>
      <point><x>0</x><y>5.25</y></point>
      <point><x>25.0</x><y>5.25</y></point>
      <point><x>50</x><y>5.25</y></point>
      <lineMarking>dashed</lineMarking>
    </leftBound>
    <rightBound>
      <point><x>0</x><y>1.75</y></point>
      <point><x>25.0</x><y>1.75</y></point>
      <point><x>50</x><y>1.75</y></point>
    </rightBound>
    <adjacentRight ref="100" drivingDir="same"/>
    <speedLimit>13.89</speedLimit>
  </lanelet>
  <obstacle id="1">
    <role>static</role>
    <type>parkedVehicle</type>
    <shape>
      <rectangle>
        <length>4.5</length>
        <width>1.8</width>
        <orientation>0.0</orientation>
        <center><x>0.0</x><y>0.0</y></center>
      </rectangle>
    </shape>
    <initialState>
      <position><point><x>30.0</x><y>3.5</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>0.0</exact></velocity>
    </initialState>
  </obstacle>
  <obstacle id="2">
    <role>dynamic</role>
    <type>car</type>
    <shape>
      <rectangle>
        <length>4.5</length>
        <width>1.8</width>
      </rectangle>
    </shape>
    <initialState>
      <position><point><x>20.0</x><y>0.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>5.0</exact></velocity>
    </initialState>
    <trajectory>
      <state>
        <position><point><x>20.5</x><y>0.0</y></point></position>
        <orientation><exact>0.0</exact></orientation>
        <time><exact>1</exact></time>
        <velocity><exact>5.0</exact></velocity>
      </state>
      <state>
        <position><point><x>21.0</x><y>0.0</y></point></position>
        <orientation><intervalStart>-0.02</intervalStart><intervalEnd>0.02</intervalEnd></orientation>
        <time><exact>2</exact></time>
        <velocity><exact>5.0</exact></velocity>
      </state>
    </trajectory>
  </obstacle>
  <obstacle id="3">
    <role>dynamic</role>
    <type>pedestrian</type>
    <shape>
      <circle><radius>0.35</radius></circle>
    </shape>
    <trajectory>
      <state>
        <position><point><x>60.0</x><y>-3.0</y></point></position>
        <orientation><exact>1.5708</exact></orientation>
        <time><exact>0</exact></time>
        <velocity><exact>1.2</exact></velocity>
      </state>
      <state>
        <position><point><x>60.0</x><y>-2.88</y></point></position>
        <orientation><exact>1.5708</exact></orientation>
        <time><exact>1</exact></time>
        <velocity><exact>1.2</exact></velocity>
      </state>
    </trajectory>
  </obstacle>
  <planningProblem id="900">
    <initialState>
      <position><point><x>5.0</x><y>0.2</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>6.0</exact></velocity>
      <acceleration><exact>0.0</exact></acceleration>
      <yawRate><exact>0.0</exact></yawRate>
      <slipAngle><exact>0.0</exact></slipAngle>
    </initialState>
    <goalState>
      <position>
        <rectangle>
          <length>10.0</length>
          <width>3.5</width>
          <orientation>0.0</orientation>
          <center><x>85.0</x><y>0.0</y></center>
        </rectangle>
      </position>
      <time><intervalStart>80</intervalStart><intervalEnd>120</intervalEnd></time>
      <velocity><intervalStart>0.0</intervalStart><intervalEnd>10.0</intervalEnd></velocity>
      <orientation><intervalStart>-0.3</intervalStart><intervalEnd>0.3</intervalEnd></orientation>
    </goalState>
  </planningProblem>
</commonRoad>
