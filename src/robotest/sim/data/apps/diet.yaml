# NutriPal: diet assistant with register and login, a food diary and goals.
name: diet
title: NutriPal
device_class: phone
icon: leaf
state: {user: "", pass: "", registered: false, logged_in: false, kcal: 0, meals: 0, goal: 2000, water: 0, vegan: false}
start: welcome
screens:
  - id: welcome
    title: NutriPal
    enter_lines: 5
    widgets:
      - {id: help, kind: icon, icon: bell, box: [316, 54, 404, 100], action: {lines: 2, goto: tips}}
      - {id: hero, kind: image, icon: leaf, height: 320}
      - {id: slogan, kind: text, text: "Eat well, feel well"}
      - {id: to_login, kind: button, text: Log in, action: {lines: 2, goto: login}}
      - {id: to_register, kind: button, text: Create account, action: {lines: 2, goto: register}}
  - id: register
    title: Register
    back_button: true
    enter_lines: 6
    widgets:
      - {id: r_user_label, kind: text, text: Username}
      - {id: r_user, kind: input, text: Username, bind: user, sample: "anna"}
      - {id: r_pass_label, kind: text, text: Password}
      - {id: r_pass, kind: input, text: Password, bind: pass, secret: true, sample: "pass1"}
      - id: r_vegan
        kind: checkbox
        text: I am vegan
        bind: vegan
      - id: r_submit
        kind: button
        text: Sign up
        action: {lines: 6, guard: "user != \"\" and len(pass) >= 4", set: {registered: true}, goto: login, replace: true,
                 then_lines: 4, else: {lines: 3}}
  - id: login
    title: Log in
    back_button: true
    enter_lines: 5
    widgets:
      - {id: l_user_label, kind: text, text: Username}
      - {id: l_user, kind: input, text: Username, bind: user, sample: "anna"}
      - {id: l_pass_label, kind: text, text: Password}
      - {id: l_pass, kind: input, text: Password, bind: pass, secret: true, sample: "pass1"}
      - id: l_submit
        kind: button
        text: Log in
        action: {lines: 5, guard: "registered and user != \"\" and pass != \"\"", set: {logged_in: true}, goto: diary,
                 replace: true, then_lines: 4, else: {lines: 3}}
  - id: tips
    title: Tips
    back_button: true
    enter_lines: 3
    widgets:
      - id: tip_list
        kind: list
        rows: [Drink water, Eat vegetables, Sleep 8 hours, Walk daily, Less sugar, More fibre, Cook at home, Plan meals]
        row_action: {handler: tips.open, lines: 2}
  - id: diary
    title: Diary
    enter_lines: 7
    widgets:
      - {id: total, kind: text, text: "{kcal} kcal of {goal}"}
      - {id: ring, kind: image, icon: chart, height: 200}
      - id: add_meal
        kind: button
        text: Add meal
        action: {lines: 3, guard: "logged_in", goto: food, then_lines: 1, else: {lines: 2, goto: login}}
      - id: add_water
        kind: button
        text: Add water
        action: {lines: 2, guard: "water < 8", set: {water: "water + 1"}, then_lines: 1, else: {lines: 2}}
      - {id: goals_btn, kind: button, text: Goals, action: {lines: 2, goto: goals}}
      - {id: logout, kind: button, text: Log out, action: {lines: 3, set: {logged_in: false, kcal: 0}, goto: welcome, replace: true}}
  - id: food
    title: Add food
    back_button: true
    enter_lines: 5
    widgets:
      - id: foods
        kind: list
        rows:
          - {text: Oatmeal, subtitle: 150 kcal, icon: food}
          - {text: Chicken salad, subtitle: 350 kcal, icon: food}
          - {text: Tofu bowl, subtitle: 400 kcal, icon: food}
          - {text: Apple, subtitle: 80 kcal, icon: food}
          - {text: Pizza slice, subtitle: 300 kcal, icon: food}
          - {text: Yoghurt, subtitle: 120 kcal, icon: food}
          - {text: Pasta, subtitle: 500 kcal, icon: food}
          - {text: Smoothie, subtitle: 200 kcal, icon: food}
          - {text: Burger, subtitle: 700 kcal, icon: food}
          - {text: Soup, subtitle: 180 kcal, icon: food}
        row_action: {handler: food.add, lines: 4, guard: "kcal < 3000", set: {kcal: "kcal + 250", meals: "meals + 1"},
                     back: true, then_lines: 3, else: {lines: 2}}
  - id: goals
    title: Goals
    back_button: true
    enter_lines: 5
    widgets:
      - {id: goal_text, kind: text, text: "Daily goal {goal} kcal"}
      - {id: goal_slider, kind: slider, text: Goal, bind: goal, min: 1200, max: 3200}
      - id: save_goal
        kind: button
        text: Save goal
        action: {lines: 4, guard: "goal >= 1500", back: true, then_lines: 2, else: {lines: 3, goto: goal_warning}}
  - id: goal_warning
    title: Goal too low
    modal: true
    enter_lines: 2
    widgets:
      - {id: warn_text, kind: text, text: "Below 1500 kcal is not advised"}
      - {id: warn_ok, kind: button, text: OK, action: {lines: 1, back: true}}
crashes:
  - {id: crash_login_vegan, screen: login, widget: l_submit, when: "vegan and registered and user != \"\" and pass != \"\""}
  - {id: crash_food_overflow, screen: food, widget: foods, when: "meals >= 3 and item == 8"}
