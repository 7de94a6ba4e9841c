<?xml version="1.0" encoding="UTF-8" ?>
<!-- sphflex example: 2-D Poiseuille channel between an inlet and an outlet zone (no gravity).
     A steady parabolic inlet profile (velocitytimes3, Umax = 1 m/s, zero at both walls), an
     outlet with the velocity extrapolated from the fluid and the density fixed, DBC walls,
     laminar viscosity nu = 0.1 m^2/s: Re = U_mean H / nu = 6.7. The steady solution is the same
     parabola everywhere (docs/validation.md "Inlet/outlet channel"). Written for sphflex in
     DualSPHysics' XML format (DualSPHysics reads it too). Resolution: dp = H / 20 here; the
     study runs 20, 40 and 80 particles across with - -dp. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="0" comment="Gravitational acceleration" units_comment="m/s^2" />
            <rhop0 value="1000" comment="Reference density of the fluid" units_comment="kg/m^3" />
            <rhopgradient value="1" comment="Initial density gradient 1:Rhop0, 2:Water column, 3:Max. water height (default=2)" />
            <hswl value="0.0" auto="false" comment="Maximum still water level to calculate speedofsound using coefsound" units_comment="metres (m)" />
            <gamma value="7" comment="Polytropic constant for water used in the state equation" />
            <speedsystem value="1" auto="false" comment="Maximum system speed (the inlet's peak velocity)" />
            <coefsound value="20" comment="Coefficient to multiply speedsystem" />
            <speedsound value="0" auto="true" comment="Speed of sound to use in the simulation (by default speedofsound=coefsound*speedsystem)" />
            <coefh value="1.0" comment="Coefficient to calculate the smoothing length (h=coefh*sqrt(3*dp^2) in 3D)" />
            <cflnumber value="0.2" comment="Coefficient to multiply dt" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="10" />
        <geometry>
            <predefinition>
                <newvarcte chan_h="1.0" chan_l="3.0" inout_layers="4" dom_padding="0.2" />
            </predefinition>
            <definition dp="0.05" units_comment="metres (m)">
                <pointref x="0" y="0" z="0" />
                <pointmin x="#-(inout_layers+4)*Dp-dom_padding" y="0.0" z="#-dom_padding" />
                <pointmax x="#chan_l+(inout_layers+4)*Dp+dom_padding" y="0.0" z="#chan_h+dom_padding" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="#chan_l" y="2" z="#chan_h" />
                    </drawbox>
                    <setmkfluid mk="1" />
                    <drawbox>
                        <boxfill>left</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="#chan_l" y="2" z="#chan_h" />
                    </drawbox>
                    <setmkfluid mk="2" />
                    <drawbox>
                        <boxfill>right</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="#chan_l" y="2" z="#chan_h" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>top | bottom</boxfill>
                        <point x="#-(inout_layers+4)*Dp" y="-1" z="0" />
                        <size x="#chan_l+2*(inout_layers+4)*Dp" y="2" z="#chan_h" />
                        <layers vdp="0,1,2" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <special>
            <inout>
                <determlimit value="1e-3" comment="Use 1e-3 for first_order or 1e+3 for zeroth_order (default=1e+3)" />
                <extrapolatemode value="3" comment="Calculation mode for rhop and velocity extrapolation from ghost nodes 1:fast-single, 2:single, 3:double (default=1)" />
                <inoutzone>
                    <refilling value="0" comment="Refilling mode. 0:Simple full, 1:Simple below zsurf, 2:Advanced for reverse flows (very slow) (default=1)" />
                    <inputtreatment value="2" comment="Treatment of fluid entering the zone. 0:No changes, 1:Convert fluid (necessary for outlet), 2:Remove fluid (recommended for inlet)" />
                    <layers value="#inout_layers" comment="Number of inlet/outlet particle layers" />
                    <zone2d comment="Input zone for 2-D simulations">
                        <particles mkfluid="1" direction="right" />
                    </zone2d>
                    <imposevelocity mode="1" comment="Imposed velocity 0:fixed value, 1:variable value, 2:Extrapolated value (default=0)">
                        <velocitytimes3 comment="Parabolic inlet velocity in time: ramped up over 0.5 s, then steady">
                            <timevalue time="0.0" v="0" v2="0.0" v3="0.0" z="0.0" z2="#chan_h/2" z3="#chan_h" />
                            <timevalue time="0.5" v="0" v2="1.0" v3="0.0" z="0.0" z2="#chan_h/2" z3="#chan_h" />
                            <timevalue time="100" v="0" v2="1.0" v3="0.0" z="0.0" z2="#chan_h/2" z3="#chan_h" />
                        </velocitytimes3>
                    </imposevelocity>
                    <imposerhop mode="2" comment="Outlet rhop 0:Imposed fixed value, 1:Hydrostatic, 2:Extrapolated from ghost nodes (default=0)"/>
                    <imposezsurf mode="0" comment="Inlet Z-surface 0:Imposed fixed value, 1:Imposed variable value, 2:Calculated from fluid domain (default=0)">
                        <zsurf value="#chan_h" comment="Characteristic inlet Z-surface (used for Hydrostatic option)" units_comment="m" />
                    </imposezsurf>
                </inoutzone>
                <inoutzone>
                    <refilling value="2" comment="Refilling mode. 0:Simple full, 1:Simple below zsurf, 2:Advanced for reverse flows (very slow) (default=1)" />
                    <inputtreatment value="1" comment="Treatment of fluid entering the zone. 0:No changes, 1:Convert fluid (necessary for outlet), 2:Remove fluid (recommended for inlet)" />
                    <layers value="#inout_layers" comment="Number of inlet/outlet particle layers" />
                    <zone2d comment="Input zone for 2-D simulations">
                        <particles mkfluid="2" direction="left" />
                    </zone2d>
                    <imposevelocity mode="2" comment="Imposed velocity 0:fixed value, 1:variable value, 2:Extrapolated value (default=0)" />
                    <imposerhop mode="0" comment="Outlet rhop 0:Imposed fixed value, 1:Hydrostatic, 2:Extrapolated from ghost nodes (default=0)"/>
                </inoutzone>
            </inout>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="2" comment="Step Algorithm 1:Verlet, 2:Symplectic (default=1)" />
            <parameter key="Kernel" value="2" comment="Interaction Kernel 1:Cubic Spline, 2:Wendland (default=2)" />
            <parameter key="ViscoTreatment" value="2" comment="Viscosity formulation 1:Artificial, 2:Laminar+SPS (default=1)" />
            <parameter key="Visco" value="0.1" comment="Kinematic viscosity" units_comment="m^2/s" />
            <parameter key="ViscoBoundFactor" value="1" comment="Multiply viscosity value with boundary (default=1)" />
            <parameter key="DensityDT" value="1" comment="Density Diffusion Term 0:None, 1:Molteni, 2:Fourtakas, 3:Fourtakas(full) (default=0)" />
            <parameter key="DensityDTvalue" value="0.1" comment="DDT value (default=0.1)" />
            <parameter key="DtAllParticles" value="1" comment="Velocity of particles used to calculate DT. 1:All, 0:Only fluid/floating (default=0)" />
            <parameter key="TimeMax" value="6.0" comment="Time of simulation" units_comment="seconds" />
            <parameter key="TimeOut" value="0.5" comment="Time out data" units_comment="seconds" />
            <simulationdomain comment="Defines domain of simulation (default=Uses minimum and maximum position of the generated particles)">
                <posmin x="default - 5%" y="default" z="default - 5%" />
                <posmax x="default + 5%" y="default" z="default + 5%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
