<?xml version="1.0" encoding="UTF-8" ?>
<!-- Still water in a tank: 0.4 m wide, 0.3 m deep, dynamic-boundary walls of three layers.
     Used by test_still_water.py: after settling the pressure is hydrostatic. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <rhopgradient value="2" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="10" />
            <speedsound value="0" auto="true" />
            <coefh value="1.0" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.015">
                <pointmin x="-0.06" y="0" z="-0.06" />
                <pointmax x="0.5" y="0" z="0.5" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox><boxfill>solid</boxfill><point x="0" y="-1" z="0" /><size x="0.405" y="2" z="0.3" /></drawbox>
                    <setmkbound mk="0" />
                    <drawbox><boxfill>bottom | left | right</boxfill><point x="0" y="-1" z="0" /><size x="0.405" y="2" z="0.42" />
                        <layers vdp="0,1,2" /></drawbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <special>
            <gauges>
                <default>
                    <computedt value="0.05" />
                    <output value="true" />
                    <outputdt value="0" />
                </default>
                <velocity name="Vel_mid"><point x="0.2" y="0" z="0.15" /></velocity>
                <maxz name="Surface"><point0 x="0.2" y="0" z="0" /><height value="0.5" /><distlimit coefdp="1" /></maxz>
                <force name="Tank"><target mkbound="0" /></force>
                <swl name="Level"><pointdp coefdp="0.25" /><point0 x="0.2" y="0" z="0.1" /><point2 x="0.2" y="0" z="0.45" /></swl>
            </gauges>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="1" />
            <parameter key="Visco" value="0.1" />
            <parameter key="DensityDT" value="2" />
            <parameter key="TimeMax" value="2.5" />
            <parameter key="TimeOut" value="0.05" />
        </parameters>
    </execution>
</case>
