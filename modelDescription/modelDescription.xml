<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from src/fmi/variables/table.rs by the package-fmu binary (option write-model-description); checked by tests/fmi/description.rs. Do not edit by hand. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="TankSlosh"
  guid="{fcb95ed5-9524-4862-82fd-5f68d9a7ffc0}"
  description="Liquid sloshing in a railway tank car: total-Lagrangian ANCF liquid bricks with penalty incompressibility and penalty wall contact (Shi, Wang and Wu 2018); inputs: tank pose and velocity; outputs: force and moment of the liquid on the tank"
  version="0.1.0"
  generationTool="tankslosh 0.1.0 (src/fmi/description.rs)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="TankSlosh"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    canNotUseMemoryManagementFunctions="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    needsExecutionTool="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="s/m">
      <BaseUnit m="-1" s="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="Pa.s">
      <BaseUnit kg="1" m="-1" s="-1"/>
    </Unit>
    <Unit name="Pa.s2/m2">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="Pa/m1.5"/>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="SolverMethod" description="Time integrator">
      <Enumeration>
        <Item name="explicit" value="1" description="Central difference with the automatic stable step"/>
        <Item name="implicit" value="2" description="Generalized-alpha with Newton iterations"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="VolumetricRule" description="Where the incompressibility penalty J-1 is evaluated">
      <Enumeration>
        <Item name="full" value="1" description="At every point of the element quadrature"/>
        <Item name="reduced" value="2" description="At the 2x2x2 Gauss points"/>
        <Item name="meanDilatation" value="3" description="Once per element, with the mean dilatation V/V0"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard (a step that could not be completed)"/>
    <Category name="logStatusError" description="Messages with status fmi2Error (refused calls, invalid values)"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal (internal failures)"/>
    <Category name="logEvents" description="Lifecycle: initialization, state save/restore, reset"/>
    <Category name="logCalls" description="Every call of the FMI API with its arguments (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="4" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="tank.x" valueReference="1" description="Tank origin (centre of the tank on its axis), world x" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="tank.y" valueReference="2" description="Tank origin, world y (lateral)" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="tank.z" valueReference="3" description="Tank origin, world z (up; gravity acts along -z)" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="tank.roll" valueReference="4" description="Roll angle about the tank x axis (intrinsic z-y-x: applied last)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="tank.pitch" valueReference="5" description="Pitch angle about the once-rotated y axis (intrinsic z-y-x)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="tank.yaw" valueReference="6" description="Yaw angle about the world z axis (intrinsic z-y-x: applied first)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="tank.vx" valueReference="7" description="Velocity of the tank origin, world x; used when motion.velocityInputs, and always as the initial velocity" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="tank.vy" valueReference="8" description="Velocity of the tank origin, world y; used when motion.velocityInputs, and always as the initial velocity" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="tank.vz" valueReference="9" description="Velocity of the tank origin, world z; used when motion.velocityInputs, and always as the initial velocity" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="tank.wx" valueReference="10" description="Angular velocity of the tank, world x; used when motion.velocityInputs, and always as the initial angular velocity" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="tank.wy" valueReference="11" description="Angular velocity of the tank, world y; used when motion.velocityInputs, and always as the initial angular velocity" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="tank.wz" valueReference="12" description="Angular velocity of the tank, world z; used when motion.velocityInputs, and always as the initial angular velocity" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="tank.radius" valueReference="101" description="Radius R of the cylindrical shell (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="1.4"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="tank.length" valueReference="102" description="Length L of the cylindrical part only, along the tank x axis, heads excluded (overall length L + 2 tank.headDepth; &gt;= 0, &gt; 0 with flat ends)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="12.0"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="tank.headDepth" valueReference="103" description="Semi-axis a of the semi-ellipsoidal heads along the axis (&gt;= 0; 0 = flat ends)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="fill.height" valueReference="104" description="Liquid height at rest above the bottom of the tank (0 &lt; h &lt; 2 tank.radius); not used when fill.volumeFraction is set" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="1.4"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="fill.volumeFraction" valueReference="122" description="Fill as a fraction of the tank&apos;s volume, heads included (0 &lt; f &lt; 1); sets the fill height instead of fill.height; 0 = not used (the default)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="liquid.density" valueReference="105" description="Liquid density (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" min="0.0" start="1000.0"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="liquid.viscosity" valueReference="106" description="Dynamic (shear) viscosity of the liquid (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa.s" min="0.0" start="0.00093"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="liquid.bulkModulus" valueReference="107" description="Penalty bulk modulus k of the incompressibility energy k/2 (J-1)^2 per reference volume (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0.0" start="1000000.0"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="liquid.bulkViscosity" valueReference="108" description="Penalty bulk viscosity c of the energy c/2 (dJ/dt)^2 per reference volume (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa.s" min="0.0" start="10000.0"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="liquid.dilatationModulus" valueReference="129" description="Stiffness k_d of each element&apos;s linear dilatation moments, energy k_d/2 sum_i m_i^2 added to the penalty: the liquid&apos;s bulk modulus against the compression a rigid tank acceleration causes (&gt;= 0; 0 = the paper&apos;s penalty alone)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="liquid.shearStabilization" valueReference="119" description="Shear stabilization modulus G of a weak deviatoric elastic energy G |dev E|^2 per reference volume; holds the zero-stiffness vortical modes (&gt;= 0; stiffens sloshing by about G/(rho g h))" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0.0" start="10.0"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="contact.stiffness" valueReference="109" description="Contact pressure coefficient K in p = K d^1.5 (1 + chi dd/dt) + C dd/dt |dd/dt| (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa/m1.5" min="0.0" start="100000000.0"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="contact.damping" valueReference="110" description="Contact damping C of the term C dd/dt |dd/dt| (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa.s2/m2" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="contact.huntCrossley" valueReference="111" description="Hunt-Crossley damping factor chi (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s/m" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="contact.friction" valueReference="112" description="Coulomb friction coefficient between liquid and wall (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="contact.frictionSlipSpeed" valueReference="113" description="Slip speed below which friction is regularized linearly (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.0" start="0.001"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="solver.maxStep" valueReference="114" description="Largest internal integration step (0 &lt; maxStep &lt;= 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" max="1.0" start="0.01"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="solver.rhoInfinity" valueReference="115" description="Spectral radius at infinite frequency of the generalized-alpha integrator (0..1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.8"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="solver.newtonTolerance" valueReference="116" description="Relative tolerance of the Newton iterations (0 &lt; tol &lt; 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="3e-5"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="solver.explicitSafety" valueReference="117" description="Safety factor on the estimated explicit stability limit (0 &lt; s &lt;= 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.8"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="gravity" valueReference="118" description="Magnitude of gravity, acting along world -z (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" start="9.81"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="guard.minJacobianWarning" valueReference="123" description="Validity guard: below this smallest J = det F a step is kept with a warning (soft limit, 0 to 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.75"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="guard.minJacobianDiscard" valueReference="124" description="Validity guard: at or below this smallest J = det F a step is discarded (hard limit, 0 to 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.5"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="guard.volumeErrorWarning" valueReference="125" description="Validity guard: beyond this relative volume error |V/V0 - 1| a step is kept with a warning (soft limit, &gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" start="0.03"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="guard.volumeErrorDiscard" valueReference="126" description="Validity guard: beyond this relative volume error |V/V0 - 1| a step is discarded (hard limit, &gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" start="0.1"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="guard.penetrationWarning" valueReference="127" description="Validity guard: beyond this largest penetration into the wall, as a fraction of tank.radius, a step is kept with a warning (soft limit, &gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" start="0.15"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="guard.penetrationDiscard" valueReference="128" description="Validity guard: beyond this largest penetration into the wall, as a fraction of tank.radius, a step is discarded (hard limit, &gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" start="0.5"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="solver.viscousThreshold" valueReference="121" description="The viscous stress is computed only when the estimated viscous damping ratio 2 nu k^2/omega of the first sloshing mode reaches this value (&gt;= 0; 0 = always; water in the default tank: 7e-7)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" start="0.0001"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="vtk.interval" valueReference="120" description="Time between VTK snapshots when vtk.directory is set: written at the start time and at the first communication point at or after each further multiple (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.1"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="contact.pointsPerEdge" valueReference="201" description="Contact sample points per element edge on boundary faces (1..8; n x n per face)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="8" start="4"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="mesh.nx" valueReference="202" description="Liquid elements along the tank axis (1..32)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="32" start="1"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="mesh.ny" valueReference="203" description="Liquid elements across the tank (1..32)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="32" start="3"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="mesh.nz" valueReference="204" description="Liquid elements vertically (1..32; nx ny nz &lt;= 4096)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="32" start="2"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="solver.method" valueReference="205" description="Time integrator: 1 explicit central difference, 2 implicit generalized-alpha" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="SolverMethod" start="2"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="solver.quadrature" valueReference="206" description="Gauss points per direction of the element quadrature (2..4)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="2" max="4" start="4"/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="solver.volumetricRule" valueReference="207" description="Where J-1 is evaluated: 1 full quadrature, 2 reduced 2x2x2, 3 mean dilatation" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="VolumetricRule" start="1"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="vtk.pointsPerEdge" valueReference="208" description="VTK samples per element edge (3..16): (n-1)^3 hexahedra per element show the curved element shape" causality="parameter" variability="fixed" initial="exact">
      <Integer min="3" max="16" start="6"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="motion.velocityInputs" valueReference="301" description="true: tank.v* and tank.w* are read at every communication point; false: velocities are reconstructed from the poses" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="solver.jacobianReuse" valueReference="302" description="true: the implicit integrator keeps its factorized iteration matrix across steps and refreshes it when Newton contracts slowly; false: forms and factorizes it at the start of every step" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="solver.singlePrecision" valueReference="303" description="true: the implicit integrator factorizes its iteration matrix and solves with it in single precision (fast); false: in double precision, which with solver.secantUpdates = false makes results a smooth function of the inputs (runs whose inputs differ by an ulp stay together)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="solver.secantUpdates" valueReference="304" description="true: Broyden&apos;s secant updates improve the kept iteration matrix within a step (fewer refreshes); false: plain corrections with the kept matrix (see solver.singlePrecision)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="solver.predictedConvergence" valueReference="305" description="true: an implicit step is accepted when the Newton iteration&apos;s observed contraction predicts the corrected iterate&apos;s residual within the tolerance, without evaluating it (one force evaluation fewer in most steps); false: every accepted iterate is evaluated" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="vtk.directory" valueReference="401" description="VTK output directory (created if needed; relative to the working directory of the process): tank.vtu, liquid_NNNNNN.vtu and the series liquid.pvd, all in the tank frame; empty = no output (the default)" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="fill.heightUsed" valueReference="501" description="The fill height at rest the simulation uses: fill.height, or the height of fill.volumeFraction" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="force.x" valueReference="1001" description="Force of the liquid on the tank, world x" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="force.y" valueReference="1002" description="Force of the liquid on the tank, world y" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="force.z" valueReference="1003" description="Force of the liquid on the tank, world z (about -weight at rest)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="moment.x" valueReference="1004" description="Moment of the liquid force about the tank origin, world x" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="moment.y" valueReference="1005" description="Moment of the liquid force about the tank origin, world y" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="moment.z" valueReference="1006" description="Moment of the liquid force about the tank origin, world z" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="centroid.x" valueReference="1007" description="Liquid centroid, world x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="centroid.y" valueReference="1008" description="Liquid centroid, world y" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 65 -->
    <ScalarVariable name="centroid.z" valueReference="1009" description="Liquid centroid, world z" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 66 -->
    <ScalarVariable name="forceTank.x" valueReference="1010" description="Force of the liquid on the tank, tank x (along the axis)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 67 -->
    <ScalarVariable name="forceTank.y" valueReference="1011" description="Force of the liquid on the tank, tank y" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 68 -->
    <ScalarVariable name="forceTank.z" valueReference="1012" description="Force of the liquid on the tank, tank z" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 69 -->
    <ScalarVariable name="momentTank.x" valueReference="1013" description="Moment of the liquid force about the tank origin, tank x" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 70 -->
    <ScalarVariable name="momentTank.y" valueReference="1014" description="Moment of the liquid force about the tank origin, tank y" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 71 -->
    <ScalarVariable name="momentTank.z" valueReference="1015" description="Moment of the liquid force about the tank origin, tank z" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 72 -->
    <ScalarVariable name="centroidTank.x" valueReference="1016" description="Liquid centroid, tank x" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 73 -->
    <ScalarVariable name="centroidTank.y" valueReference="1017" description="Liquid centroid, tank y" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 74 -->
    <ScalarVariable name="centroidTank.z" valueReference="1018" description="Liquid centroid, tank z" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 75 -->
    <ScalarVariable name="liquid.mass" valueReference="1019" description="Liquid mass (integral of density over the reference volume; constant)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- 76 -->
    <ScalarVariable name="liquid.volume" valueReference="1020" description="Current liquid volume (integral of J over the reference volume)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m3"/>
    </ScalarVariable>
    <!-- 77 -->
    <ScalarVariable name="liquid.volumeError" valueReference="1021" description="Relative volume error V/V0 - 1 (incompressibility penalty quality)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 78 -->
    <ScalarVariable name="liquid.kineticEnergy" valueReference="1022" description="Kinetic energy of the liquid, world frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- 79 -->
    <ScalarVariable name="liquid.potentialEnergy" valueReference="1023" description="Gravity (relative to z = 0), penalty and contact energies" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- 80 -->
    <ScalarVariable name="liquid.minJacobian" valueReference="1024" description="Smallest J = det F over the quadrature points (mesh quality; must stay &gt; 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 81 -->
    <ScalarVariable name="contact.maxPenetration" valueReference="1025" description="Largest penetration of the liquid boundary into the wall: over the whole surface, sampled on 9 points per element edge (edges and corners of the faces included), and the contact points" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 82 -->
    <ScalarVariable name="liquid.maxRelativeSpeed" valueReference="1026" description="Largest node speed relative to the tank&apos;s rigid motion" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 83 -->
    <ScalarVariable name="forceMean.x" valueReference="1027" description="Force of the liquid on the tank averaged over the last communication step (impulse / step, from the liquid&apos;s momentum balance), world x: feed this back to conserve momentum exactly" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 84 -->
    <ScalarVariable name="forceMean.y" valueReference="1028" description="The same, world y" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 85 -->
    <ScalarVariable name="forceMean.z" valueReference="1029" description="The same, world z" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 86 -->
    <ScalarVariable name="solver.steps" valueReference="2001" description="Internal integration steps since the start (saturates at 2^31-1)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- 87 -->
    <ScalarVariable name="solver.newtonIterations" valueReference="2002" description="Newton iterations since the start, implicit integrator (saturates at 2^31-1)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- 88 -->
    <ScalarVariable name="solver.factorizations" valueReference="2003" description="Factorizations of the implicit iteration matrix since the start (saturates at 2^31-1): the Newton matrix is formed again when Newton contracts slowly" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
      <Unknown index="85" dependencies=""/>
      <Unknown index="86" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
