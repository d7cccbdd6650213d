<!--
  kartcli's example vehicle file: a fictional club kart (125 cc two-stroke, 97 kg of
  kart and a 75 kg driver), written for kartcli in the layout fastest-lap reads
  (github.com/juanmanzanero/fastest-lap, <vehicle type="kart-6dof">). Every number is
  kartcli's own, chosen to be plausible; none is measured.
  Chassis frame: origin at G, x forward, z down (an axle's z is G's height less
  its tyre's radius). Tyres: Magic Formula coefficients, fastest-lap's signs.
-->
<vehicle type="kart-6dof">
    <front-axle model="axle-car">
        <track units="m">1.07</track>
        <stiffness>
            <chassis>15.5e3</chassis>
            <antiroll>0.0</antiroll>
        </stiffness>
        <beta-steering>
            <left>-0.045</left>
            <right>0.045</right>
        </beta-steering>
    </front-axle>

    <rear-axle model="axle-car">
        <track units="m">1.18</track>
        <stiffness>
            <chassis>52.0e3</chassis>
            <antiroll>0.0</antiroll>
        </stiffness>
        <inertia>0.24</inertia>
        <smooth_throttle_coeff>0.02</smooth_throttle_coeff>
        <brakes>
            <max_torque units="N.m">170.0</max_torque>
        </brakes>
        <engine>
            <maximum-power units="kW">18.5</maximum-power>
        </engine>
    </rear-axle>

    <chassis model="chassis-car">
        <com>0.0 0.0 -0.27</com>
        <front_axle>0.628 0.0 0.142</front_axle>
        <rear_axle>-0.412 0.0 0.13</rear_axle>
        <mass>172.0</mass>
        <inertia>
            <Ixx>18.5</Ixx>
            <Ixy>0.0</Ixy>
            <Ixz>3.5</Ixz>
            <Iyx>0.0</Iyx>
            <Iyy>13.0</Iyy>
            <Iyz>0.0</Iyz>
            <Izx>3.5</Izx>
            <Izy>0.0</Izy>
            <Izz>26.4</Izz>
        </inertia>
        <aerodynamics>
            <rho>1.225</rho>
            <cd>0.85</cd>
            <cl>0.0</cl>
            <area units="m2">0.55</area>
        </aerodynamics>
    </chassis>

    <!-- Rear tyres drive and brake: both directions. -->
    <rear-tire model="tire-pacejka" type="normal">
        <radius>0.14</radius>
        <radial-stiffness>58.0e3</radial-stiffness>
        <radial-damping>0.9e3</radial-damping>
        <nominal-vertical-load>520</nominal-vertical-load>
        <lambdaFz0>1.5</lambdaFz0>
        <Fz-max-ref2>1.1</Fz-max-ref2>
        <longitudinal>
            <pure>
                <pCx1>1.9</pCx1>
                <pDx1>1.05</pDx1>
                <pEx1>0.8</pEx1>
                <pKx1>22.5</pKx1>
                <pKx2>2.5</pKx2>
                <pKx3>-0.3</pKx3>
            </pure>
            <combined>
                <rBx1>12.0</rBx1>
                <rCx1>1.1</rCx1>
            </combined>
        </longitudinal>
        <lateral>
            <pure>
                <pCy1>1.8</pCy1>
                <pDy1>1.35</pDy1>
                <pEy1>0.6</pEy1>
                <pKy1>38.0</pKy1>
                <pKy2>1.55</pKy2>
                <pKy4>1.9</pKy4>
            </pure>
            <combined>
                <rBy1>10.0</rBy1>
                <rCy1>0.9</rCy1>
            </combined>
        </lateral>
    </rear-tire>

    <!-- Front tyres only steer: the longitudinal coefficients are unused. -->
    <front-tire model="tire-pacejka" type="only lateral">
        <radius>0.128</radius>
        <radial-stiffness>52.0e3</radial-stiffness>
        <radial-damping>0.9e3</radial-damping>
        <nominal-vertical-load>480</nominal-vertical-load>
        <lambdaFz0>1.5</lambdaFz0>
        <Fz-max-ref2>1.1</Fz-max-ref2>
        <longitudinal>
            <pure>
                <pCx1>0.0</pCx1>
                <pDx1>0.0</pDx1>
                <pEx1>0.0</pEx1>
                <pKx1>0.0</pKx1>
                <pKx2>0.0</pKx2>
                <pKx3>0.0</pKx3>
            </pure>
            <combined>
                <rBx1>0.0</rBx1>
                <rCx1>0.0</rCx1>
            </combined>
        </longitudinal>
        <lateral>
            <pure>
                <pCy1>1.7</pCy1>
                <pDy1>1.4</pDy1>
                <pEy1>0.5</pEy1>
                <pKy1>31.8</pKy1>
                <pKy2>1.45</pKy2>
                <pKy4>1.85</pKy4>
            </pure>
            <combined>
                <rBy1>0.0</rBy1>
                <rCy1>0.0</rCy1>
            </combined>
        </lateral>
    </front-tire>
</vehicle>
