<?xml version="1.0" encoding="UTF-8"?>
<!-- Loader class: a set-based prediction (occupancySet). Obstacle 30 starts at x = 60; its occupied sets are x in [61, 66] at time step 1 and x in [62, 72] over steps 2 to 4. Each becomes a part of obstacle 30 present only in its time interval (an exact step k covers k*dt -/+ dt/2). -->
<commonRoad commonRoadVersion="2020a" benchmarkID="AMB_Occupancy-1_1_S-1" timeStepSize="0.1" date="2026-12-17" author="Amble" affiliation="" source="hand-made">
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
  <dynamicObstacle id="30">
    <type>car</type>
    <shape>
      <rectangle><length>4.0</length><width>2.0</width></rectangle>
    </shape>
    <initialState>
      <position><point><x>60.0</x><y>0.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>10.0</exact></velocity>
    </initialState>
    <occupancySet>
      <occupancy>
        <shape>
          <polygon>
            <point><x>61</x><y>-1.0</y></point>
            <point><x>66</x><y>-1.0</y></point>
            <point><x>66</x><y>1.0</y></point>
            <point><x>61</x><y>1.0</y></point>
          </polygon>
        </shape>
        <time><exact>1</exact></time>
      </occupancy>
      <occupancy>
        <shape>
          <polygon>
            <point><x>62</x><y>-1.0</y></point>
            <point><x>72</x><y>-1.0</y></point>
            <point><x>72</x><y>1.0</y></point>
            <point><x>62</x><y>1.0</y></point>
          </polygon>
        </shape>
        <time><intervalStart>2</intervalStart><intervalEnd>4</intervalEnd></time>
      </occupancy>
    </occupancySet>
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
