<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PmsmPlant" guid="{07cce9c9-bba4-2f1c-3a23-8fbd6031a95c}" description="PMSM speed servo G(s)=K/(s^3+tau1 s^2+tau2 s) from q-axis current (A) to speed (rpm), load torque as T_L/C_m subtracted from iq" generationTool="fopid-fmu fmi2-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="PmsmPlant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="rpm"><BaseUnit s="-1" rad="1" factor="0.10471975511965977"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1/s2"><BaseUnit s="-2"/></Unit>
    <Unit name="N.m/A"><BaseUnit kg="1" m="2" s="-2" A="-1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Calls that return fmi2Error, with the reason (always logged)"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning or fmi2Discard, with the reason"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.0001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="iq_ref" valueReference="0" description="q-axis current reference" causality="input" variability="continuous">
      <Real unit="A" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="load_torque" valueReference="1" description="load torque T_L" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="speed" valueReference="2" description="motor speed n" causality="output" variability="continuous" initial="calculated">
      <Real unit="rpm"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="K" valueReference="3" description="plant gain K of G(s)=K/(s^3+tau1 s^2+tau2 s)" causality="parameter" variability="fixed" initial="exact">
      <Real start="47979.257"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="tau1" valueReference="4" description="tau1 = 1/T_l" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="127.38"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="tau2" valueReference="5" description="tau2 = K_s/(R T_s T_l)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" start="9995.678"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="torque_constant" valueReference="6" description="C_m: the load enters as T_L/C_m subtracted from iq (eq. 25)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/A" start="1"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="initial_speed" valueReference="7" description="speed at t0 (plant otherwise at rest)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rpm" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="8"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
