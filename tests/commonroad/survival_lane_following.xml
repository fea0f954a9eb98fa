<?xml version="1.0" encoding="UTF-8"?>
<!-- Loader class: a goal with only a time window (drive safely until t). Lanelet 1 forks into 2 (a 90 degree left turn, the smaller id) and 3 (straight on); 3 continues into 4. Lane following takes the successor of smallest heading change (3), and stops once the chain covers the window at the pace (8 s at 10 m/s from x = 5: 85 m, so 1 -> 3, 100 m), before 4. -->
<commonRoad commonRoadVersion="2020a" benchmarkID="AMB_Survival-1_1_T-1" timeStepSize="0.1" date="2026-12-17" author="Amble" affiliation="" source="hand-made">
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
    <successor ref="3"/>
    <laneletType>urban</laneletType>
  </lanelet>
  <lanelet id="2">
    <leftBound>
      <point><x>50.0000</x><y>1.7500</y></point>
      <point><x>53.5604</x><y>2.1007</y></point>
      <point><x>56.9840</x><y>3.1392</y></point>
      <point><x>60.1392</x><y>4.8257</y></point>
      <point><x>62.9047</x><y>7.0953</y></point>
      <point><x>65.1743</x><y>9.8608</y></point>
      <point><x>66.8608</x><y>13.0160</y></point>
      <point><x>67.8993</x><y>16.4396</y></point>
      <point><x>68.2500</x><y>20.0000</y></point>
    </leftBound>
    <rightBound>
      <point><x>50.0000</x><y>-1.7500</y></point>
      <point><x>54.2432</x><y>-1.3321</y></point>
      <point><x>58.3234</x><y>-0.0944</y></point>
      <point><x>62.0837</x><y>1.9155</y></point>
      <point><x>65.3796</x><y>4.6204</y></point>
      <point><x>68.0845</x><y>7.9163</y></point>
      <point><x>70.0944</x><y>11.6766</y></point>
      <point><x>71.3321</x><y>15.7568</y></point>
      <point><x>71.7500</x><y>20.0000</y></point>
    </rightBound>
    <predecessor ref="1"/>
    <laneletType>urban</laneletType>
  </lanelet>
  <lanelet id="3">
    <leftBound>
      <point><x>50</x><y>1.75</y></point>
      <point><x>100</x><y>1.75</y></point>
    </leftBound>
    <rightBound>
      <point><x>50</x><y>-1.75</y></point>
      <point><x>100</x><y>-1.75</y></point>
    </rightBound>
    <predecessor ref="1"/>
    <successor ref="4"/>
    <laneletType>urban</laneletType>
  </lanelet>
  <lanelet id="4">
    <leftBound>
      <point><x>100</x><y>1.75</y></point>
      <point><x>150</x><y>1.75</y></point>
    </leftBound>
    <rightBound>
      <point><x>100</x><y>-1.75</y></point>
      <point><x>150</x><y>-1.75</y></point>
    </rightBound>
    <predecessor ref="3"/>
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
      <time><intervalStart>40</intervalStart><intervalEnd>80</intervalEnd></time>
    </goalState>
  </planningProblem>
</commonRoad>
