<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FopidController" guid="{e730bc0b-2ac8-1ff8-ebe2-f514133c9950}" description="Simplified fractional-order PID speed controller C(s)=Kp(1+Ki s^-lambda+Kd s^mu), sampled at Ts, manual gains or tuned from (wc, pm, a)" generationTool="fopid-fmu fmi2-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="FopidController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="rpm"><BaseUnit s="-1" rad="1" factor="0.10471975511965977"/></Unit>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="deg"><BaseUnit rad="1" factor="0.017453292519943295"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1/s2"><BaseUnit s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Calls that return fmi2Error, with the reason (always logged)"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning or fmi2Discard, with the reason"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.0001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="reference" valueReference="0" description="speed reference" causality="input" variability="continuous">
      <Real unit="rpm" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="measurement" valueReference="1" description="measured speed" causality="input" variability="continuous">
      <Real unit="rpm" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="u" valueReference="2" description="q-axis current reference (controller output)" causality="output" variability="discrete" initial="calculated">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="Kp" valueReference="3" description="manual proportional gain (C1, eq. 30)" causality="parameter" variability="fixed" initial="exact">
      <Real start="8.032"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="Ki" valueReference="4" description="manual integral gain" causality="parameter" variability="fixed" initial="exact">
      <Real start="13.207"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="Kd" valueReference="5" description="manual derivative gain" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0076"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="lambda" valueReference="6" description="manual integral order" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.983"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="mu" valueReference="7" description="manual derivative order" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.983"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="sample_period" valueReference="8" description="controller sample period Ts" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0001"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="u_min" valueReference="9" description="lower output limit (active only if limit_output)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="A" start="-1000000"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="u_max" valueReference="10" description="upper output limit (active only if limit_output)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="A" start="1000000"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="oustaloup_wb" valueReference="11" description="lower edge of the Oustaloup band" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.01"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="oustaloup_wh" valueReference="12" description="upper edge of the Oustaloup band" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="100000"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="wc" valueReference="13" description="design crossover (design mode)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="40"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="pm" valueReference="14" description="design phase margin (design mode)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="deg" start="55"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="a" valueReference="15" description="design coefficient a of Kd = 1/(a Ki) (design mode)" causality="parameter" variability="fixed" initial="exact">
      <Real start="9.968"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="plant_K" valueReference="16" description="plant gain K for design mode" causality="parameter" variability="fixed" initial="exact">
      <Real start="47979.257"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="plant_tau1" valueReference="17" description="plant tau1 for design mode" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="127.38"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="plant_tau2" valueReference="18" description="plant tau2 for design mode" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" start="9995.678"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="active_Kp" valueReference="19" description="proportional gain in use" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="active_Ki" valueReference="20" description="integral gain in use" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="active_Kd" valueReference="21" description="derivative gain in use" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="active_lambda" valueReference="22" description="integral order in use" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="active_mu" valueReference="23" description="derivative order in use" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="approximation" valueReference="24" description="approximation of s^alpha: 1 = Oustaloup, 2 = Gruenwald-Letnikov" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="1"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="oustaloup_order" valueReference="25" description="Oustaloup order N (2N+1 sections)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="5"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="gl_memory" valueReference="26" description="Gruenwald-Letnikov memory (samples)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="10000"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="design_mode" valueReference="27" description="tune the gains from wc, pm, a and the plant model instead of using Kp..mu" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="limit_output" valueReference="28" description="saturate u to [u_min, u_max] (with anti-windup)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="20" dependencies="4 5 6 7 8 14 15 16 17 18 19 28"/>
      <Unknown index="21" dependencies="4 5 6 7 8 14 15 16 17 18 19 28"/>
      <Unknown index="22" dependencies="4 5 6 7 8 14 15 16 17 18 19 28"/>
      <Unknown index="23" dependencies="4 5 6 7 8 14 15 16 17 18 19 28"/>
      <Unknown index="24" dependencies="4 5 6 7 8 14 15 16 17 18 19 28"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
